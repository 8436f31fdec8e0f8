"""The topology kernel on the shipped vehicle kinds (examples/cooperrider_car.toml: one car on
two bogies; tgv_like.toml: power cars and a Jakobs set; talgo_like_13_power_heads.toml:
power cars on bogies at the ends of the articulated set), on straight track with Joly's
geometry and Kalker's linear law (the linear model's contact)."""

import sys
from pathlib import Path

import numpy as np
import pytest

from raildyn.linear.modal import state_matrix
from raildyn.model.assembly import assemble
from raildyn.simulation import static_equilibrium
from raildyn.simulation.topology_system import TopologySystem
from raildyn.spec.train import NonlinearData
from raildyn.spec.vehicles import load

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from test_topology_kernel import central_jacobian, straight_track  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
V = 30.0


@pytest.mark.parametrize("example", ["cooperrider_car.toml", "tgv_like.toml",
                                     "talgo_like_13_power_heads.toml"])
def test_vehicle_kinds_on_the_topology_kernel(example):
    """For each vehicle kind: the static wheel loads in the kernel's equilibrium sum to the
    weight and equal the linear model's (rail reactions, to 1e-9), and the kernel's Jacobian
    at that equilibrium equals the linear state matrix A(V) (central differences, 1e-6 of its
    largest entry). The couplers are assembled unstrained at the vehicles' own static state,
    as the builders' static loads assume: without that reference deflection the couplers'
    vertical stiffness carries weight between the vehicles in the kernel's equilibrium (25 %
    of a wheel load on the power-head set), checked below by dropping it. The consist
    description has no [nonlinear] table: the default materials are passed (the Joly contact
    does not read the profiles)."""
    consist = load(EXAMPLES / example)
    model = assemble(consist)
    red = model.reduction
    system = TopologySystem(model, straight_track(), V, contact="joly",
                            nonlinear=NonlinearData())
    x0 = static_equilibrium(system, 0.0)
    Q = system.diagnostics(0.0, x0)[1][:, :, 0].sum(axis=1)
    weight = consist.options.gravity * sum(b.mass for b in red.topology.bodies)
    assert Q.sum() == pytest.approx(weight, rel=1e-9)
    np.testing.assert_allclose(Q, model.axle_loads, rtol=1e-9)
    A = state_matrix(model, V)
    a = system.arrays
    order = np.concatenate([a["pos_q"], a["pos_v"], a["pos_s"][:system.n_internal]])
    J = central_jacobian(system, 0.0, x0)[np.ix_(order, order)]
    assert J.shape == A.shape
    assert np.max(np.abs(J - A)) < 1e-6 * np.max(np.abs(A))
    kinds = {c.kind for c in red.topology.connections}
    if "coupler" in kinds:                   # the reference deflection matters (the test bites)
        system.data.l_d0[:] = 0.0
        Q0 = system.diagnostics(0.0, static_equilibrium(system, 0.0))[1][:, :, 0].sum(axis=1)
        assert np.max(np.abs(Q0 - model.axle_loads) / model.axle_loads) > 1e-3
