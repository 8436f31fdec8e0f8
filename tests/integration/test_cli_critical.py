"""``raildyn critical-speed``: JSON layout, files written, input errors."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "examples" / "wheelset_rig.toml"


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "raildyn.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)


def test_bifurcation_json_and_files(tmp_path):
    p = _cli("critical-speed", str(RIG), "--method", "bifurcation", "--speeds", "104:120:8",
             "--contact", "joly", "--creep-law", "johnson-vermeulen", "--t-end", "8",
             "--workers", "2", "--json", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["method"] == "bifurcation" and d["kind"] == "rig"
    assert d["speeds"] == [104.0, 112.0, 120.0]
    assert abs(d["linear_critical_speed"] - 112.76) < 0.05
    assert d["sustained_large"] == [False, False, True]
    assert d["nonlinear_critical_speed"] == 120.0 and d["bifurcation"] == "supercritical"
    # every number with a unit is named in "units"
    assert d["units"]["amplitude_large"] == "m" and d["units"]["speeds"] == "m/s"
    assert d["units"]["nonlinear_critical_speed"] == "m/s" and d["units"]["wall_s"] == "s"
    assert set(d["units"]) <= set(d)
    assert (tmp_path / "critical_speed_bifurcation.nc").is_file()
    assert (tmp_path / "critical_speed_bifurcation.png").stat().st_size > 1000


def test_ramp_text_and_errors():
    p = _cli("critical-speed", str(RIG), "--method", "ramp", "--speeds", "100:125:1",
             "--contact", "joly", "--creep-law", "johnson-vermeulen", "--disturbance", "0.003")
    assert p.returncode == 0, p.stderr
    assert "limit cycle dies out at" in p.stdout and "112.76" in p.stdout
    p = _cli("critical-speed", str(RIG), "--method", "ramp", "--speeds", "100:125:1",
             "--contact", "joly", "--creep-law", "fastsim")
    assert p.returncode != 0 and "creep_law" in p.stderr


def test_consist_bifurcation_json_and_files(tmp_path):
    """A consist file (the Cooperrider car, topology kernel) at 40 and 58 m/s: at 58 m/s,
    above its nonlinear critical speed, the large disturbance keeps the flange-bounded
    hunting cycle (2–4 mm) and the small one stays below 1 mm; at 40 m/s both end on the
    sub-millimetre oscillation of raildyn's table near the centre; the linear reference is
    the linear model's 108.4 m/s (docs/findings.md, "Cooperrider car")."""
    p = _cli("critical-speed", str(ROOT / "examples" / "cooperrider_car.toml"), "--method",
             "bifurcation", "--speeds", "40:58:18", "--t-end", "6", "--workers", "1", "--json",
             "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["kind"] == "train" and d["speeds"] == [40.0, 58.0]
    assert abs(d["linear_critical_speed"] - 108.4) < 0.1
    assert 2e-3 < d["amplitude_large"][1] < 4e-3 and d["sustained_large"][1]
    assert d["amplitude_small"][1] < 1e-3
    assert max(d["amplitude_small"][0], d["amplitude_large"][0]) < 1e-3
    assert (tmp_path / "critical_speed_bifurcation.png").stat().st_size > 1000


def test_a_ramp_stopped_early_says_so(tmp_path):
    """A ramp whose run stops before its end (a stop event) reports the planned ramp, where
    it stopped and that the speed where the cycle dies out is not determined, instead of
    "90.0 → 90.0 m/s" and "not within the ramp"."""
    import dataclasses

    import raildyn
    from raildyn.nonlinear_stability import ramp_critical_speed
    r = ramp_critical_speed(raildyn.load(RIG), 100.0, 90.0, deceleration=5.0,
                            disturbance=3e-3, contact="joly", creep_law="johnson-vermeulen")
    assert r.status == "completed" and not r.stopped_early
    assert "100.0 → 90.0 m/s" in r.summary()
    k = 5
    cut = dataclasses.replace(r, t=r.t[:k], u=r.u[:k], speed=r.speed[:k],
                              envelope=r.envelope[:k], status="lift_off",
                              message="wheel lift-off", nonlinear_critical_speed=None)
    text = cut.summary()
    assert cut.stopped_early and "100.0 → 90.0 m/s" in text
    assert f"run: lift_off (wheel lift-off) at t = {r.t[k - 1]:.2f} s" in text
    assert "not determined: the run stopped at 100.0 m/s, before the ramp's end at 90.0" in text
    d = cut.to_json_dict()
    assert d["stopped_early"] is True and d["v_end_planned"] == 90.0
    assert d["units"]["v_end_planned"] == "m/s" and d["units"]["deceleration"] == "m/s^2"
    assert "amplitude_small" not in d["units"]         # only the keys this JSON has
    # and it can be written (NetCDF has no boolean attribute: --out crashed on it)
    import xarray as xr
    back = xr.load_dataset(cut.to_netcdf(tmp_path / "ramp.nc"))
    assert back.attrs["stopped_early"] == 1 and back.attrs["v_end_planned"] == 90.0
    assert xr.load_dataset(r.to_netcdf(tmp_path / "full.nc")).attrs["stopped_early"] == 0
