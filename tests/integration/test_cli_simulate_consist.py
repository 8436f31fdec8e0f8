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


def test_consist_on_irregular_track_is_a_one_line_error(capsys):
    rc = main(["simulate", str(EX / "cooperrider_car.toml"), "--track",
               str(EX / "straight_irregular_b176_high.toml"), "--speed", "30", "--json"])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert "irregularities" in err and "topology kernel" in err and "\n" not in err
