"""``raildyn simulate`` on a consist file (the topology kernel): the Cooperrider car of
examples/cooperrider_car.toml, a short run on examples/curve_R1500.toml."""

import json
from pathlib import Path

import numpy as np
import pytest

from raildyn.cli import main
from raildyn.results.simulation import Simulation

EX = Path(__file__).resolve().parents[2] / "examples"


def test_consist_file_json_summary_and_outputs(capsys, tmp_path):
    """1 s at 40 m/s on the initial straight: the summary's largest unloading ΔQ/Q is that of
    the dataset's (Q0 the run's static wheel load), the NetCDF file reads back with the body
    motions of all 7 bodies, and the wheel loads sum to the weight (1e-6)."""
    rc = main(["simulate", str(EX / "cooperrider_car.toml"), "--track",
               str(EX / "curve_R1500.toml"), "--speed", "40", "--t-end", "1.0",
               "--output-rate", "50", "--out", str(tmp_path), "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "completed" and out["speed"] == 40.0
    sim = Simulation.from_netcdf(tmp_path / "simulation.nc")
    ds = sim.dataset
    assert ds.sizes["body"] == 7 and ds.sizes["rodal"] == 4
    assert out["max"]["delta_q_over_q"] == pytest.approx(
        float(ds["delta_q_over_q"].max()), rel=1e-12)
    mass = 44388.0 + 2 * 2918.9 + 4 * 1022.0          # the file's bodies
    Q = ds["vertical_force"].sum(("rodal", "wheel")).values
    np.testing.assert_allclose(Q, 9.81 * mass, rtol=1e-6)
    assert (tmp_path / "simulation_wheel_forces.png").stat().st_size > 1000


def test_consist_on_irregular_track_records_the_rails_under_its_wheelsets(capsys, tmp_path):
    """The Cooperrider car 0.6 s at 30 m/s on the B176-high straight (the topology kernel
    over irregular track): the run completes and the Dataset's rails under each wheelset are
    the track file's irregularities faded in over 50 m ahead of the leading wheelset
    (raildyn.simulation.excitation.faded), at the wheelset's own distance (1e-12 m)."""
    from raildyn.simulation.excitation import faded, rail_positions
    from raildyn.track.spec import load_track
    rc = main(["simulate", str(EX / "cooperrider_car.toml"), "--track",
               str(EX / "straight_irregular_b176_high.toml"), "--speed", "30", "--t-end",
               "0.6", "--output-rate", "50", "--out", str(tmp_path), "--json"])
    assert rc == 0, capsys.readouterr().err
    assert json.loads(capsys.readouterr().out)["status"] == "completed"
    ds = Simulation.from_netcdf(tmp_path / "simulation.nc").dataset
    rails = ds["rail_position"].values                 # (time, wheelset, channel)
    assert np.max(np.abs(rails[-1])) > 1e-4            # the irregularities reached the wheels
    irr = load_track(EX / "straight_irregular_b176_high.toml").irregularities
    station = dict(zip(ds["body"].values, ds["body_station"].values))
    x = np.array([float(station[name]) for name in ds["running_gear_body"].values])
    s = x[None, :] + 30.0 * ds.time.values[:, None]
    expected = rail_positions(faded(irr, float(x.max()), 50.0), s)
    np.testing.assert_allclose(rails, expected, rtol=0, atol=1e-12)


def test_consist_creep_law_per_wheel(capsys, tmp_path):
    """[nonlinear.creep_laws] on a consist file: the named wheelset runs without creep forces
    (zero through the run, while the others carry lateral ones), the NetCDF file records
    each wheel's law and the report names the wheels of their own law."""
    text = (EX / "cooperrider_car.toml").read_text()
    train = tmp_path / "car.toml"
    train.write_text(text + '\n[nonlinear.creep_laws]\n"wheelset 1" = "none"\n')
    rc = main(["simulate", str(train), "--track", str(EX / "curve_R1500.toml"), "--speed",
               "40", "--t-end", "0.5", "--output-rate", "50", "--out", str(tmp_path / "run"),
               "--json"])
    assert rc == 0
    assert json.loads(capsys.readouterr().out)["status"] == "completed"
    ds = Simulation.from_netcdf(tmp_path / "run" / "simulation.nc").dataset
    laws = ds["wheel_creep_law"].values
    assert laws.shape == (4, 2) and list(laws[0]) == ["none", "none"]
    assert set(laws[1:].ravel()) == {ds.attrs["creep_law"]}
    for name in ("lateral_creep_force", "longitudinal_creep_force", "spin_creep_moment"):
        assert np.all(ds[name].values[:, 0] == 0.0)       # (time, rodal, wheel)
    # on the initial straight the others carry lateral creep forces (the longitudinal ones
    # are µN there)
    assert np.all(np.abs(ds["lateral_creep_force"].values[:, 1:]).max(axis=0) > 1.0)
    # the report names the wheels of their own law
    html = tmp_path / "report.html"
    assert main(["report", str(tmp_path / "run"), "-o", str(html), "--train", str(train)]) == 0
    assert "(other wheels: wheelset 1 left: none; wheelset 1 right: none)" in html.read_text()
