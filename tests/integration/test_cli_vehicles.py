"""``raildyn modes`` and ``raildyn stability`` on the three vehicle-kind examples (a car on two
bogies, a Jakobs set between power cars, the Talgo set between power cars)."""

import json

import numpy as np
import pytest

import raildyn
from raildyn.cli import main

from ..conftest import EXAMPLES

FILES = ["cooperrider_car.toml", "tgv_like.toml", "talgo_like_13_power_heads.toml"]


@pytest.mark.parametrize("name", FILES)
def test_modes_json(name, capsys):
    path = EXAMPLES / name
    assert main(["modes", str(path), "--speed", "40", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    model = raildyn.assemble(raildyn.load(path))
    assert out["ndof"] == model.ndof and len(out["modes"]) == model.n_states
    got = np.sort_complex(np.array([complex(*m["eigenvalue"]) for m in out["modes"]]))
    ref = np.sort_complex(raildyn.modes(model, 40.0).eigenvalues)
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name", FILES)
def test_stability_json(name, capsys, tmp_path):
    assert main(["stability", str(EXAMPLES / name), "--speeds", "20:100:40", "--tolerance", "5", "--json",
                 "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["speeds"] == [20.0, 60.0, 100.0]
    assert (tmp_path / "stability.nc").stat().st_size > 1000


def test_modes_table_output(capsys):
    assert main(["modes", str(EXAMPLES / "cooperrider_car.toml"), "--speed", "40"]) == 0
    text = capsys.readouterr().out
    assert "23 independent coordinates" in text


def test_sensitivity_on_a_bogie_car(capsys):
    """`raildyn sensitivity` on the Cooperrider car above its critical speed: more secondary
    lateral damping stabilises its hunting (dσ/dp < 0)."""
    assert main(["sensitivity", str(EXAMPLES / "cooperrider_car.toml"), "--speed", "110",
                 "--param", "secondary_types.cooperrider.cy", "--mode", "max_real_part",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["eigenvalue"][0] > 0.0                       # above 108.4 m/s: unstable
    assert out["sensitivities"]["secondary_types.cooperrider.cy"]["dsigma_dp"] < 0.0
