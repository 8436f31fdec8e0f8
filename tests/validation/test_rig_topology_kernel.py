"""The wheelset rig on the topology kernel (``raildyn.simulation.rig`` is an adapter over
:class:`~raildyn.simulation.topology_system.TopologySystem`), pinned to the rig's former own
kernel.

Before that kernel was removed its right-hand side was compared with this one at random states
of the centred-running range (no lift-off): equal to round-off for Joly + kalker-linear (the
forces do not depend on N) and within 5e-3 relative for the laws that depend on N (the former
kernel stopped its normal-force iteration after two fixed-point passes; run to convergence it
agreed to 1e-14). The reference numbers below are that former kernel's, recorded then (commit
"Topology kernel: speed ramp, dead loads, ..."): the tolerances cover the iteration's
difference (observed: 2e-4 relative on the limit-cycle amplitudes, 1.3 µm on a 2 mm free
decay over 1 s).
"""

from pathlib import Path

import numpy as np
import pytest

import raildyn
from raildyn.nonlinear_stability.methods import (
    NonlinearCase,
    ramp_critical_speed,
    run_case,
)
from raildyn.simulation.rig import RigSystem, simulate_rig
from raildyn.simulation.topology_system import TopologySystem
from raildyn.spec.train import NonlinearData
from raildyn.track.spec import load_track

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "examples" / "wheelset_rig.toml"


@pytest.fixture(scope="module")
def rig():
    return raildyn.load(RIG)


@pytest.mark.parametrize("contact,law,speed,amp0,t_end,expected", [
    ("joly", "johnson-vermeulen", 116.0, 6e-3, 10.0, 0.6095596e-3),
    ("joly", "johnson-vermeulen", 124.0, 6e-3, 10.0, 1.5590746e-3),
    ("table", None, 60.0, 3e-3, 4.0, 0.3640653e-3),
    ("table", None, 90.0, 3e-3, 4.0, 1.0436934e-3),
])
def test_limit_cycle_amplitudes_of_the_former_kernel(rig, contact, law, speed, amp0, t_end,
                                                     expected):
    """Limit-cycle amplitude max |u| over the last quarter of the run (run_case, the
    bifurcation diagram's cases) equals the former kernel's to 1e-3 relative."""
    case = NonlinearCase(rig, None, contact, law, t_end, t_end / 4, 200.0)
    r = run_case((case, speed, amp0))
    assert r["status"] == "completed"
    assert r["amplitude"] == pytest.approx(expected, rel=1e-3)


def test_free_decay_of_the_former_kernel(rig):
    """Table contact + Shen–Hedrick–Elkins at 80 m/s from u = 2 mm (rtol 1e-9): u(t) every
    0.1 s equals the former kernel's to 5 µm (0.25 % of the initial displacement)."""
    ref = 1e-3 * np.array([2.0, 0.76446, 0.54218, -0.38030, -0.82567, -0.24858, 0.64082,
                           0.72995, -0.09016, -0.79657, -0.51506])
    run = simulate_rig(RigSystem(rig), 80.0, 1.0, initial_state=[2e-3, 0, 0, 0],
                       output_rate=10.0, rtol=1e-9, atol=np.full(4, 1e-12))
    assert run.status == "completed"
    assert np.max(np.abs(run.u - ref)) < 5e-6


@pytest.mark.parametrize("contact,law,v0,v1,dec,expected", [
    ("joly", "johnson-vermeulen", 130.0, 95.0, 1.0, 113.51),
    ("table", None, 100.0, 30.0, 2.0, 58.2),
])
def test_ramp_critical_speed_of_the_former_kernel(rig, contact, law, v0, v1, dec, expected):
    """The deceleration ramp V(t) = V0 − a t (kernel speed ramp) from 3 mm: the limit cycle
    dies out at the former kernel's speed (output every 5 ms: 0.01 m/s resolution at 2 m/s²)."""
    r = ramp_critical_speed(rig, v0, v1, deceleration=dec, disturbance=3e-3, contact=contact,
                            creep_law=law)
    assert r.nonlinear_critical_speed == pytest.approx(expected, abs=0.02)


def test_speed_ramp_is_the_speed_and_the_distance_run(rig):
    """On a curve (frame loads depend on the station's track position): the right-hand side
    with the ramp V(t) = V0 + a t at time t equals the one at constant speed V(t) whose
    stations are shifted to the ramp's distance V0 t + a t²/2; below V_min the ramp holds
    V_min and the distance grows at V_min."""
    model = raildyn.assemble(rig)
    track = load_track(ROOT / "examples" / "curve_R1500.toml")
    nlp = NonlinearData(creep_law="johnson-vermeulen")
    v0, a = 60.0, -2.0
    ramp = TopologySystem(model, track, v0, contact="joly", nonlinear=nlp, acceleration=a,
                          speed_min=40.0, rear_position=150.0)
    x = ramp.pack(np.array([2e-3, 1e-3]), np.array([0.01, -0.02]))
    # t = 2 s in the entry clothoid (s = 266 m), t = 12.9 s (V_min since 10 s) in the exit one
    for t, V, dist in [(2.0, v0 + a * 2.0, v0 * 2.0 + 0.5 * a * 4.0),
                       (12.9, 40.0, v0 * 10.0 + 0.5 * a * 100.0 + 40.0 * 2.9)]:
        const = TopologySystem(model, track, V, contact="joly", nonlinear=nlp,
                               rear_position=150.0 + dist - V * t)
        unshifted = TopologySystem(model, track, V, contact="joly", nonlinear=nlp,
                                   rear_position=150.0)
        f_ramp, f_const = ramp.fun(t, x), const.fun(t, x)
        assert np.abs(f_ramp - unshifted.fun(t, x)).max() > 1e-3 * np.abs(f_ramp).max()
        np.testing.assert_allclose(f_ramp, f_const, rtol=1e-9, atol=1e-12)
