"""``raildyn response``: JSON keys, files written, one-line errors."""

import json

import numpy as np
import xarray as xr

import raildyn
from raildyn.cli import main

from ..conftest import EXAMPLES

RESTRAIN = [a for e in ("front_end", "rear_end") for a in (
    "--set", f"{e}.condition=restrained", "--set", f"{e}.lateral_stiffness=2e6",
    "--set", f"{e}.yaw_stiffness=2e7", "--set", f"{e}.lateral_damping=2e5")]


def test_response_json_has_speed_and_every_output(capsys, tmp_path):
    argv = (["response", str(EXAMPLES / "talgo_like_5.toml"), "--speed", "25",
            "--track-psd", "FRA-5", "--band", "2:200", "--json", "--out", str(tmp_path)]
            + RESTRAIN)
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"name", "speed", "speed_units", "track_psd", "wavelength_band_m",
                        "frequency_range_hz", "outputs", "N_MV"}
    assert out["speed"] == 25.0 and out["speed_units"] == "m/s"
    # the conditions of the run: which PSD, which band, over which frequencies
    assert out["track_psd"] == "FRA-5" and out["wavelength_band_m"] == "2-200"
    assert out["name"] == raildyn.load(EXAMPLES / "talgo_like_5.toml").name
    lo, hi = out["frequency_range_hz"]
    assert 0.0 < lo < hi
    names = list(out["outputs"])
    assert "car3.mid.ay" in names and "gear6.wheel_rail_lateral_force" in names
    assert len(names) == 5 * 3 * 2 + 6 * 3
    for v in out["outputs"].values():
        assert set(v) == {"rms", "unit"} and v["rms"] > 0
    assert out["outputs"]["car1.rear.az"]["unit"] == "m/s^2"
    assert out["outputs"]["gear2.wheel_rail_lateral_force"]["unit"] == "N"
    ds = xr.open_dataset(tmp_path / "response.nc")
    over = {a.split("=")[0]: a.split("=")[1] for a in RESTRAIN if "=" in a}
    ref = raildyn.response(raildyn.load(EXAMPLES / "talgo_like_5.toml", over), 25.0,
                           track_psd="FRA-5", wavelength_band=(2, 200))
    np.testing.assert_allclose(ds["rms"].values, ref.dataset["rms"].values, rtol=1e-12)
    assert (tmp_path / "response_psd.png").stat().st_size > 0
    assert (tmp_path / "response_frf.png").stat().st_size > 0


def test_response_errors_are_one_line(capsys):
    code = main(["response", str(EXAMPLES / "talgo_like_5.toml"), "--speed", "25"])
    err = capsys.readouterr().err
    assert code == 2 and "linearly unstable at 25 m/s" in err and "Traceback" not in err
    code = main(["response", str(EXAMPLES / "talgo_like_5.toml"), "--speed", "25", "--band",
                 "3-150"] + RESTRAIN)
    err = capsys.readouterr().err
    assert code == 2 and "--band" in err and "Traceback" not in err
    code = main(["response", str(EXAMPLES / "talgo_like_5.toml"), "--speed", "-3"] + RESTRAIN)
    err = capsys.readouterr().err
    assert code == 2 and "speed" in err and len(err.strip().splitlines()) == 1


def test_response_mean_comfort_per_sensor_scales_with_the_track():
    """N_MV of every sensor from the response PSDs: positive, and linear in the irregularity
    amplitude (B176 high level has larger amplitudes than low level at every wavenumber, so
    the comfort index must be larger; the ratio is bounded by the spectra's amplitude ratios)."""
    over = {a.split("=")[0]: a.split("=")[1] for a in RESTRAIN if "=" in a}
    train = raildyn.load(EXAMPLES / "talgo_like_5.toml", over)
    low = raildyn.response(train, 25.0, track_psd="B176-low").mean_comfort()
    high = raildyn.response(train, 25.0, track_psd="B176-high").mean_comfort()
    assert set(low) == set(high) and "car3.mid" in low
    from raildyn.track.spectra import B176_LEVELS
    amp = [np.sqrt(h / lo) for h, lo in zip(B176_LEVELS["high"], B176_LEVELS["low"])]
    for s in low:
        assert low[s] > 0
        assert min(amp) * 0.999 <= high[s] / low[s] <= max(amp) * 1.001
