"""An output point's second pass on the topology kernel (``diagnostics_pass``: the contact
loop alone, on the first pass's workspace) gives the numbers of two whole right-hand-side
passes bit for bit — the rates, the wheel and contact-body diagnostics, the lift-off count and
the normal forces kept as the next call's warm start."""

from pathlib import Path

import numpy as np
import pytest

from raildyn.simulation import resolve_speed
from raildyn.simulation import topology_kernel as tk
from raildyn.simulation.equilibrium import static_equilibrium
from raildyn.simulation.integrate import integrate
from raildyn.simulation.topology_run import topology_model
from raildyn.simulation.topology_system import TopologySystem
from raildyn.spec.vehicles import load
from raildyn.track.spec import load_track

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("normal_passes", [1, 2])
def test_diagnostics_pass_equals_two_whole_passes(normal_passes):
    track = load_track(EXAMPLES / "curve_R1500_power_heads.toml")
    model = topology_model(load(EXAMPLES / "cooperrider_car.toml"))
    system = TopologySystem(model, track, resolve_speed(track, None, 1.0, 9.81),
                            normal_passes=normal_passes)
    run = integrate(system, static_equilibrium(system, 0.0), 0.3)
    data, D = system.data, system._kd
    compared = 0
    for k in range(0, len(run["t"]), 5):
        t, x = run["t"][k], np.ascontiguousarray(run["x"][k])
        warm = data.w_N.copy(), data.w_dT.copy()
        xd1 = np.zeros(system.n_states)
        tk.rhs(t, x, D, xd1, 1, False)
        lifts1 = tk.rhs(t, x, D, xd1, -1, False)
        w1, r1, n1 = data.diag_w.copy(), data.diag_r.copy(), data.w_N.copy()
        data.w_N[:], data.w_dT[:] = warm
        xd2 = np.zeros(system.n_states)
        lifts2 = tk.diagnostics_pass(t, x, D, xd2)
        assert lifts1 == lifts2
        assert np.array_equal(xd1, xd2)
        assert np.array_equal(w1, data.diag_w) and np.array_equal(r1, data.diag_r)
        assert np.array_equal(n1, data.w_N)
        assert np.any(data.diag_w[:, :, 2] > 0.0)          # wheels in contact: forces compared
        compared += 1
    assert compared >= 5
