"""The wheelset rig on the topology kernel against the rig's former own kernel
(``simulation/rig.py``'s ``rig_rhs``, removed after this check): the right-hand sides agree at
random states of the centred-running range (no lift-off, tread contact)."""

from pathlib import Path

import numpy as np
import pytest

import raildyn
from raildyn.simulation.rig import RigSystem
from raildyn.simulation.topology_system import TopologySystem
from raildyn.spec.train import NonlinearData
from raildyn.track.spec import parse_track

RIG = Path(__file__).resolve().parents[2] / "examples" / "wheelset_rig.toml"
TRACK = parse_track({"name": "rollers", "gauge": 1.435,
                     "rails": {"profile": "UIC60", "inclination": "1/40"},
                     "segments": [{"type": "straight", "length": 100.0}]})

# kalker-linear on Joly's geometry does not depend on N: the two kernels agree to round-off.
# The other laws depend on N: the former kernel stopped its normal-force iteration after two
# fixed-point passes, the topology kernel solves it by Newton to 1e-14 (with the former
# iteration run to convergence the two agreed to 1e-14 at the same states; as it was, to
# 5e-3 relative).
CASES = [("joly", "kalker-linear", 1e-12), ("joly", "johnson-vermeulen", None),
         ("joly", "shen-hedrick-elkins", None), ("table", "shen-hedrick-elkins", None),
         ("table", "kalker-linear", None), ("table", "johnson-vermeulen", None),
         ("table", "fastsim", None)]


@pytest.mark.parametrize("wheels", ["solid", "independent"])
@pytest.mark.parametrize("contact,law,tol", CASES)
def test_rig_rhs_equals_the_former_kernel(contact, law, tol, wheels):
    ov = {} if wheels == "solid" else {"rig.wheels": "independent", "contact.f11": 0.0}
    rig = raildyn.load(RIG, overrides=ov)
    model = raildyn.assemble(rig)
    old = RigSystem(rig, contact=contact, creep_law=law)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(30):
        v0, acc, t = rng.uniform(20.0, 150.0), rng.uniform(-2.0, 0.0), rng.uniform(0.0, 5.0)
        new = TopologySystem(model, TRACK, v0, contact=contact, creep_law=law,
                             nonlinear=NonlinearData(creep_law=law), acceleration=acc,
                             joly_saturation=True, normal_passes=2, jump_smoothing=0.0)
        x = np.array([rng.uniform(-4e-3, 4e-3), rng.uniform(-3e-3, 3e-3),
                      rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)])
        fp = old.with_speed(v0, acc)
        d, lifts = old.diagnostics(t, x, fp)
        assert lifts == 0
        fo = old.fun(t, x, fp)
        q, v, _ = new.unpack(new.fun(t, new.pack(x[:2], x[2:])))
        fn = np.concatenate([q, v])
        worst = max(worst, float(np.max(np.abs(fn - fo) / (np.abs(fo) + [1e-3, 1e-3, 1, 1]))))
    print(f"{contact} {law} {wheels}: {worst:.2e}")
    assert worst < (tol if tol is not None else 1e-2)
