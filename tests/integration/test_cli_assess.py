"""raildyn assess: EN 14363-style quantities of real runs, their limits and the report."""


import numpy as np
import pytest
import xarray as xr

from raildyn.cli import main
from raildyn.indicators import en14363 as en
from raildyn.model.assembly import axle_loads
from raildyn.spec.train import load

from ..conftest import EXAMPLES


@pytest.fixture(scope="module")
def curve_assessment(tmp_path_factory):
    out = tmp_path_factory.mktemp("assess")
    return out, main(["assess", str(EXAMPLES / "talgo_like_13.toml"), "--track",
                      str(EXAMPLES / "curve_R1500.toml"), "--speeds", "50", "--json",
                      "--out", str(out)])


def test_assess_curve_quantities_against_run_and_limits(curve_assessment, capsys):
    out, rc = curve_assessment
    assert rc == 0
    ds = xr.load_dataset(out / "assessment.nc")
    run = xr.load_dataset(out / "run_50mps.nc")
    train = load(EXAMPLES / "talgo_like_13.toml")
    # limit: 10 kN + P0/3 of the located running gear (Prud'homme, alpha = 1)
    j = int(str(ds["sum_y_2m_where"].values[0]).split()[-1]) - 1
    assert float(ds["sum_y_2m_limit"][0]) == pytest.approx(
        en.sum_y_limit(axle_loads(train)[j]), rel=1e-12)
    # physics: in the steady arc the located running gear carries a quasi-static track-shift
    # force; its 2 m mean's extreme cannot be below |median| over the arc, nor above the raw
    # signal's largest magnitude
    sy = run["sum_lateral_force"].values[:, j]
    s = run["distance"].values
    arc = (s > 200 + 120 + 170) & (s < 200 + 120 + 400)      # the whole train in the arc
    quasi = abs(np.median(sy[arc]))
    assert quasi > 1e3
    assert quasi * 0.98 <= float(ds["sum_y_2m"][0]) <= np.max(np.abs(sy)) * 1.001
    # verdicts follow values and limits
    for k in ("sum_y_2m", "y_over_q_2m", "carbody_lateral_rms", "running_gear_lateral_rms"):
        assert bool(ds[f"{k}_pass"][0]) == bool(ds[k][0] <= ds[f"{k}_limit"][0])
    assert (out / "assessment.png").is_file()


def test_assess_report_shows_the_assessment(curve_assessment, tmp_path):
    out, _ = curve_assessment
    html = tmp_path / "r.html"
    assert main(["report", str(out), "-o", str(html)]) == 0
    text = html.read_text()
    assert "Assessment (EN 14363 style)" in text and "sum_y_2m" in text and "N_MV" in text


def test_assess_bad_speeds_named(capsys):
    rc = main(["assess", str(EXAMPLES / "talgo_like_13.toml"), "--track",
               str(EXAMPLES / "curve_R1500.toml"), "--speeds", "fast"])
    assert rc == 2
    assert "--speeds" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["cooperrider_car.toml", "talgo_like_13_power_heads.toml"])
def test_assess_refuses_a_consist_file_naming_the_train(name, capsys):
    """A consist file is read as a consist (not as a Talgo set with unknown keys) and refused
    with what the assessment runs."""
    rc = main(["assess", str(EXAMPLES / name), "--track", str(EXAMPLES / "curve_R1500.toml"),
               "--speeds", "40"])
    assert rc == 2
    err = capsys.readouterr().err
    assert f"{name}: train:" in err
    assert "articulated (Talgo) set" in err and "consist files" in err
    assert "unknown key" not in err
