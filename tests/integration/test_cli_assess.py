"""raildyn assess: EN 14363-style quantities of real runs, their limits and the report."""


from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from raildyn.cli import main
from raildyn.indicators import en14363 as en
from raildyn.model.assembly import axle_loads
from raildyn.spec.train import load

from ..conftest import EXAMPLES


def _assess_on_the_curve(tmp_path_factory, train: str, speed: str):
    """``raildyn assess TRAIN --track curve_R1500.toml --speeds SPEED --json --out DIR``:
    (DIR, return code)."""
    out = tmp_path_factory.mktemp("assess")
    return out, main(["assess", str(EXAMPLES / train), "--track",
                      str(EXAMPLES / "curve_R1500.toml"), "--speeds", speed, "--json",
                      "--out", str(out)])


@pytest.fixture(scope="module")
def curve_assessment(tmp_path_factory):
    return _assess_on_the_curve(tmp_path_factory, "talgo_like_13.toml", "50")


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


@pytest.mark.parametrize("alpha", ["1.5", "0", "nan", "-0.85"])
def test_assess_alpha_outside_its_range_named(alpha, capsys):
    rc = main(["assess", str(EXAMPLES / "talgo_like_13.toml"), "--track",
               str(EXAMPLES / "curve_R1500.toml"), "--speeds", "50", "--alpha", alpha])
    err = capsys.readouterr().err
    assert rc == 2 and "alpha" in err and "(0, 1]" in err and "Traceback" not in err


def test_frame_points_are_the_bogie_frames_above_the_wheelsets():
    """EN 14363's instability criterion reads the frame above each running gear: on the
    Jakobs set every wheelset's bogie, at the wheelset's offset from the bogie centre, with
    m⁺ the bogie's mass (frame and its two wheelsets); a Talgo rodal between power cars is
    its own frame, with its own mass."""
    from raildyn.assessment import frame_points
    from raildyn.simulation.topology_run import topology_model
    from raildyn.spec.vehicles import load as load_consist
    for name in ("tgv_like.toml", "talgo_like_13_power_heads.toml"):
        topo = topology_model(load_consist(EXAMPLES / name)).reduction.topology
        bodies = {b.name: b for b in topo.bodies}
        gears = sorted((b for b in topo.bodies if b.station is not None),
                       key=lambda b: b.station)
        points = frame_points(topo)
        assert len(points) == len(gears)
        for p, g in zip(points, gears):
            if g.kind == "rodal":
                assert (p.body, p.dx, p.mass) == (g.name, 0.0, g.mass)
                continue
            frame = bodies[p.body]
            assert frame.kind == "bogie" and p.name == f"{frame.name} above {g.name}"
            assert p.dx == pytest.approx(g.x - frame.x, abs=1e-12)
            assert abs(p.dx) > 0.5                      # half a wheelbase, not the centre
            own = [w for q, w in zip(points, gears) if q.body == frame.name]
            assert len(own) == 2
            assert p.mass == pytest.approx(frame.mass + sum(w.mass for w in own), rel=1e-12)


@pytest.fixture(scope="module")
def consist_assessment(tmp_path_factory):
    return _assess_on_the_curve(tmp_path_factory, "cooperrider_car.toml", "45")


def test_assess_a_consist_against_its_run_and_limits(consist_assessment):
    """A consist (the Cooperrider car: one carbody on two bogies) is assessed like a set:
    the (ΣY)2m limit is 10 kN + P0/3 of the located wheelset's static load from the linear
    model; the instability criterion reads the bogie frames above the wheelsets, y + dx ψ
    from the run's body motion, with the bogie's mass in its limit; the value recomputed
    here from the run's NetCDF file with the indicator functions equals the assessment's; in
    the arc the located wheelset's 2 m mean of ΣY is at least its quasi-static value."""
    from raildyn.assessment import frame_points
    from raildyn.simulation.topology_run import topology_model
    from raildyn.spec.vehicles import load as load_consist
    out, rc = consist_assessment
    assert rc == 0
    ds = xr.load_dataset(out / "assessment.nc")
    run = xr.load_dataset(out / "run_45mps.nc")
    model = topology_model(load_consist(EXAMPLES / "cooperrider_car.toml"))
    names = [str(n) for n in run["running_gear_body"].values]
    where = str(ds["sum_y_2m_where"].values[0])
    j = names.index(where)
    assert float(ds["sum_y_2m_limit"][0]) == pytest.approx(
        en.sum_y_limit(model.axle_loads[j]), rel=1e-12)
    sy = run["sum_lateral_force"].values[:, j]
    s = run["distance"].values
    arc = (s > 200 + 120 + 40) & (s < 200 + 120 + 400 - 40)
    quasi = abs(np.median(sy[arc]))
    assert quasi > 5e3                                  # the leading wheelset flanging
    assert quasi * 0.98 <= float(ds["sum_y_2m"][0]) <= np.max(np.abs(sy)) * 1.001
    points = frame_points(model.reduction.topology)
    k = [p.name for p in points].index(str(ds["running_gear_lateral_rms_where"].values[0])
                                       .split(" (f0")[0])
    p = points[k]
    assert p.mass == pytest.approx(2918.9 + 2 * 1022.0, rel=1e-12)
    assert float(ds["running_gear_lateral_rms_limit"][0]) == pytest.approx(
        0.5 * (12.0 - p.mass / 1000.0 / 5.0), rel=1e-12)
    t = run["time"].values
    fs = 1.0 / float(np.median(np.diff(t)))
    y = (run["body_motion"].sel(body=p.body, dof="y")
         + p.dx * run["body_motion"].sel(body=p.body, dof="yaw")).values
    acc = np.gradient(np.gradient(y, t), t)
    f0 = float(str(ds["running_gear_lateral_rms_where"].values[0]).split("f0 = ")[1]
               .split(" Hz")[0])
    value = en.running_gear_instability(acc, fs, 45.0, f0)
    assert float(ds["running_gear_lateral_rms"][0]) == pytest.approx(value, rel=2e-3)
    assert value > 0.0
    for key in ("sum_y_2m", "y_over_q_2m", "carbody_lateral_rms", "running_gear_lateral_rms"):
        assert bool(ds[f"{key}_pass"][0]) == bool(ds[key][0] <= ds[f"{key}_limit"][0])


def test_a_sensor_not_named_after_its_body_is_shown_with_it():
    """The default sensors carry their body's name ("powercar1.rear" on "power car 1") and
    are shown as they are; a user's sensor named otherwise gets its body appended, so a
    quantity's location is never ambiguous; a running gear's frame sensor is not a carbody's."""
    from raildyn.assessment import _carbody_signals
    names = ["powercar1.rear", "seat3", "gear1.frame"]
    acc = np.arange(2 * 3 * 2, dtype=float).reshape(2, 3, 2)
    ds = xr.Dataset(
        {"sensor_acceleration": (("time", "sensor", "axis"), acc)},
        coords={"sensor": names, "axis": ["lateral", "vertical"],
                "sensor_body": ("sensor", ["power car 1", "car 2", "bogie 1"]),
                "body": ["power car 1", "car 2", "bogie 1"],
                "body_kind": ("body", ["car", "car", "bogie"])})
    lat, ver, shown = _carbody_signals(ds)
    assert shown == ["powercar1.rear", "seat3 (car 2)"]
    np.testing.assert_array_equal(lat, acc[:, :2, 0])
    np.testing.assert_array_equal(ver, acc[:, :2, 1])


def test_a_run_stopped_by_a_safety_event_fails_the_assessment():
    """A run stopped by lift-off is a running-safety exceedance: the assessment fails at that
    speed, naming the stop, even though the quantities it computed before are within their
    limits and some could not be computed; a solver failure is "not assessed", not a pass."""
    from raildyn.indicators.en14363 import QUANTITIES
    from raildyn.results.assessment import AssessmentResult
    ok = {k: {"value": 1.0, "limit": 2.0, "pass": True, "where": "wheelset 1"}
          for k in QUANTITIES}
    part = dict(list(ok.items())[:1])
    rows = [dict(speed=40.0, status="completed", message="", quantities=ok),
            dict(speed=50.0, status="lift_off", message="wheel lift-off: wheelset 2 left",
                 quantities=part)]
    r = AssessmentResult.from_rows(rows, [None, None])
    assert not r.passed and r.assessed and r.stopped_unsafe() == [50.0]
    js = r.to_json_dict()
    assert js["passed"] is False
    assert js["speeds"][0]["failed"] == [] and js["speeds"][1]["failed"] == [
        "run stopped: lift_off"]
    text = r.table()
    assert "lift-off: wheelset 2 left: a running-safety exceedance, FAIL" in text
    assert text.splitlines()[-1].startswith("running safety exceeded") and "50 m/s" in text
    from raildyn.report.html import _assessment_section
    page = _assessment_section(Path("none.nc"), r.dataset)
    assert "run stopped" in page and "wheel lift-off: wheelset 2 left" in page
    rows[1].update(status="solver_failure", message="CVODE: too much work")
    r = AssessmentResult.from_rows(rows, [None, None])
    assert not r.passed and not r.assessed and r.stopped_unsafe() == []
    assert r.table().splitlines()[-1].startswith("not every quantity")
    assert AssessmentResult.from_rows(rows[:1], [None]).passed


def test_exit_code_reports_the_verdict(monkeypatch, capsys):
    """``--exit-code``: status 3 when the assessment does not pass (a run stopped by a
    running-safety event; a speed not assessed), 0 when it passes; without the flag 0
    whatever the verdict. The assessment itself is replaced by results built from rows."""
    import raildyn.assessment
    from raildyn.cli.assess import NOT_PASSED
    from raildyn.indicators.en14363 import QUANTITIES
    from raildyn.results.assessment import AssessmentResult
    ok = {k: {"value": 1.0, "limit": 2.0, "pass": True, "where": "wheelset 1"}
          for k in QUANTITIES}
    passing = [dict(speed=40.0, status="completed", message="", quantities=ok)]
    stopped = passing + [dict(speed=50.0, status="lift_off", message="wheel lift-off",
                              quantities=dict(list(ok.items())[:1]))]
    exceeded = [dict(speed=40.0, status="completed", message="", quantities={
        **ok, "sum_y_2m": {"value": 3.0, "limit": 2.0, "pass": False, "where": "wheelset 1"}})]
    unassessed = passing + [dict(speed=50.0, status="solver_failure", message="CVODE",
                                 quantities={})]
    argv = ["assess", str(EXAMPLES / "talgo_like_13.toml"), "--track",
            str(EXAMPLES / "curve_R1500.toml"), "--speeds", "40,50"]
    for rows, expected in ((passing, 0), (stopped, NOT_PASSED), (exceeded, NOT_PASSED),
                           (unassessed, NOT_PASSED)):
        result = AssessmentResult.from_rows(rows, [None] * len(rows))
        assert result.passed == (expected == 0)
        monkeypatch.setattr(raildyn.assessment, "assess", lambda *a, _r=result, **k: _r)
        assert main(argv + ["--exit-code"]) == expected
        assert main(argv) == 0
        assert main(argv + ["--json", "--exit-code"]) == expected
    assert NOT_PASSED not in (0, 1, 2)
    capsys.readouterr()
