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


@pytest.mark.parametrize("name, speeds", [("cooperrider_car.toml", [100.0, 108.0, 116.0]),
                                          ("tgv_like.toml", [20.0, 60.0]),
                                          ("talgo_like_13_power_heads.toml", [10.0, 30.0])])
def test_stability_json(name, speeds, capsys, tmp_path):
    spec = f"{speeds[0]:g}:{speeds[-1]:g}:{speeds[1] - speeds[0]:g}"
    files = ["--out", str(tmp_path)] if name == "cooperrider_car.toml" else []
    assert main(["stability", str(EXAMPLES / name), "--speeds", spec, "--tolerance", "1",
                 "--json"] + files) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["speeds"] == speeds
    if name == "cooperrider_car.toml":      # docs/findings.md: 108.4 m/s
        assert (tmp_path / "stability.nc").stat().st_size > 1000
        assert 107.0 < out["critical_speed"] < 110.0
    else:                                   # stable over these speeds (docs/findings.md)
        assert out["critical_speed"] is None and min(out["min_damping_ratio"]) > 0.0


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
