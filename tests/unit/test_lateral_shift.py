"""The nonlinear critical speed's lateral disturbance of a consist
(:func:`raildyn.simulation.topology_run.lateral_shift`): every body moved aside by the
amplitude, nothing else moved but what the constraints impose."""

import types
from pathlib import Path

import numpy as np
import pytest

import raildyn
from raildyn.model.assembly import assemble
from raildyn.simulation.topology_run import lateral_shift

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("example", ["talgo_like_13_power_heads.toml", "tgv_like.toml"])
def test_every_body_moves_aside_and_only_the_wheelsets_roll(example):
    """1 mm: every body's y is 1 mm (1e-15); carbodies, bogie frames and running gears do not
    roll, pitch, yaw or rise (1e-15) — a minimum-norm shift rolled the carbodies by 0.4 mrad
    on these sets; the wheelsets and running gears on the rails roll by their rigid contact
    constraint alone, the same on every one (the profiles' roll over u at the centre)."""
    red = assemble(raildyn.load(EXAMPLES / example)).reduction
    system = types.SimpleNamespace(reduction=red, unpack=lambda x: (x, None, None),
                                   pack=lambda q, v, s: q)
    b = red.T @ lateral_shift(system, np.zeros(red.T.shape[1]), 1e-3)
    on_rails = {x.name for x in red.topology.bodies if x.kind in ("wheelset", "rodal")}
    wheelset_roll = []
    for (body, dof), i in red.index.items():
        if dof == "y":
            assert b[i] == pytest.approx(1e-3, abs=1e-15)
        elif dof == "roll" and body in on_rails:
            wheelset_roll.append(b[i])
        else:
            assert abs(b[i]) < 1e-15, (body, dof)
    assert len(wheelset_roll) > 4
    assert np.ptp(wheelset_roll) < 1e-15 and abs(wheelset_roll[0]) > 1e-5
