"""The Exudyn harness at the size of the peer check: a conventional car and a 3-car Jakobs set.

The descriptions below are illustrative (round values of the order of a passenger coach, not
a vehicle of the repository): they show how a vehicle with held wheels is written in the
neutral description and check, on systems of that size and with redundant constraints, that
Exudyn's constrained eigen-analysis equals the hand-built linear model to 1e-6.
"""

import numpy as np
import pytest

pytest.importorskip("exudyn")

from tests.peer.exudyn_model import (Body, Joint, Spring, exudyn_damped_eigenvalues,
                                     exudyn_modes, mac, pair_modes)
from tests.peer.linear_reference import (linear_matrices, reference_damped_eigenvalues,
                                         reference_modes)

RTOL = 1e-6

R0 = 0.46            # wheel radius: wheelset centre height [m]
HALF_GAUGE = 0.75    # lateral position of the contact points [m]
HALF_WHEELBASE = 1.25
K_WHEEL = (0.0, 1e8, 1e8)   # held wheel: stiff lateral/vertical spring at each contact [N/m]
PRIMARY = dict(stiffness=(10e6, 5e6, 1.2e6), damping=(0.0, 0.0, 5e3))
SECONDARY = dict(stiffness=(0.16e6, 0.16e6, 0.4e6), damping=(0.0, 10e3, 20e3))


def _ground(name, body, point):
    return Spring(name, body, point, None, point, K_WHEEL)


def _spring(name, a, b, point, **law):
    return Spring(name, a, point, b, point, **law)


def running_gear(tag: str, x: float, car: str | None, wheelset_held: frozenset,
                 frame_held: frozenset):
    """A two-axle bogie at x (frame, two wheelsets held on the rails) and its secondary
    suspension to ``car`` (none if None)."""
    bodies = [Body(f"frame_{tag}", 2600.0, (1700.0, 1500.0, 3000.0), (x, 0.0, 0.6), frame_held)]
    springs = []
    for k, dx in enumerate((HALF_WHEELBASE, -HALF_WHEELBASE)):
        ws = f"wheelset_{tag}{k}"
        bodies.append(Body(ws, 1800.0, (1100.0, 120.0, 1100.0), (x + dx, 0.0, R0),
                           wheelset_held))
        for side, y in (("l", HALF_GAUGE), ("r", -HALF_GAUGE)):
            springs.append(_ground(f"contact_{ws}{side}", ws, (x + dx, y, 0.0)))
            springs.append(_spring(f"primary_{ws}{side}", ws, f"frame_{tag}",
                                   (x + dx, 1.0 if side == "l" else -1.0, R0), **PRIMARY))
    if car is not None:
        for side, y in (("l", 1.2), ("r", -1.2)):
            springs.append(_spring(f"secondary_{tag}{side}", f"frame_{tag}", car,
                                   (x, y, 0.9), **SECONDARY))
        # anti-roll bar: rotational stiffness only
        springs.append(_spring(f"antiroll_{tag}", f"frame_{tag}", car, (x, 0.0, 0.9),
                               stiffness=(0.0, 0.0, 0.0),
                               rotational_stiffness=(1.5e6, 0.0, 0.0)))
    return bodies, springs


def conventional_car():
    """Carbody on two bogies, every longitudinal x held, wheelset spin (pitch) held."""
    held_x = frozenset({"x"})
    bodies = [Body("carbody", 32000.0, (56800.0, 1.97e6, 1.96e6), (0.0, 0.0, 1.8), held_x)]
    springs = []
    for tag, x in (("1", 9.5), ("2", -9.5)):
        b, s = running_gear(tag, x, "carbody", frozenset({"x", "pitch"}), held_x)
        bodies += b
        springs += s
    return bodies, springs, []


def jakobs_set(n_cars: int = 3, length: float = 18.7):
    """n carbodies on n + 1 bogies, articulated above the shared bogies; the shared bogie's
    secondary suspension carries the car ahead, the car behind hangs on the articulation.
    Only the wheelsets' x and spin are held: the set's longitudinal motion is sprung."""
    held = frozenset({"x", "pitch"})
    bodies, springs, joints = [], [], []
    ends = [length * (n_cars / 2 - i) for i in range(n_cars + 1)]   # bogie positions, front first
    for i in range(n_cars):
        bodies.append(Body(f"car{i}", 28000.0, (50000.0, 1.2e6, 1.2e6),
                           (0.5 * (ends[i] + ends[i + 1]), 0.0, 1.7)))
    for j, x in enumerate(ends):
        car = f"car{max(j - 1, 0)}"   # bogie 0 carries car 0, bogie j the car ahead of it
        b, s = running_gear(str(j), x, car, held, frozenset())
        bodies += b
        springs += s
        if 0 < j < n_cars:
            joints.append(Joint(f"articulation_{j}", f"car{j - 1}", f"car{j}", (x, 0.0, 1.2)))
            # inter-car dampers at the roof corners (no stiffness)
            for side, y in (("l", 1.3), ("r", -1.3)):
                springs.append(Spring(f"intercar_{j}{side}", f"car{j - 1}", (x + 0.3, y, 3.2),
                                      f"car{j}", (x - 0.3, y, 3.2), (0.0, 0.0, 0.0),
                                      damping=(50e3, 0.0, 0.0)))
    return bodies, springs, joints


def separated(freqs: np.ndarray, gap: float = 1e-3) -> np.ndarray:
    """Modes whose sorted neighbours are more than ``gap`` (relative) away: the others sit in
    a (near-)degenerate cluster, e.g. identical bogies' pitch, where any basis is a mode."""
    wide = np.diff(freqs) > gap * freqs[1:]
    return np.r_[True, wide] & np.r_[wide, True]


@pytest.mark.parametrize("build, n_bodies", [(conventional_car, 7), (jakobs_set, 15)],
                         ids=["conventional", "jakobs3"])
def test_vehicle_modes_equal_the_hand_built_linear_model(build, n_bodies):
    bodies, springs, joints = build()
    assert len(bodies) == n_bodies
    freqs, modes = exudyn_modes(bodies, springs, joints)
    ref_freqs, ref_modes = reference_modes(bodies, springs, joints)
    *_, constraints, _ = linear_matrices(bodies, springs, joints)
    n_free = 6 * n_bodies - np.linalg.matrix_rank(constraints)
    # held wheels: every free DOF is sprung, no rigid-body mode is left
    assert modes.n_zero_modes == 0 == ref_modes.n_zero_modes
    assert len(freqs) == n_free == len(ref_freqs)
    assert freqs == pytest.approx(ref_freqs, rel=RTOL)
    # suspension modes (below 20 Hz, where raildyn is compared): same shapes
    low = freqs < 20.0
    assert 6 <= low.sum() < len(freqs)
    macs = mac(modes.vectors[:, low], ref_modes.vectors[:, low])
    assert np.diag(macs)[separated(freqs[low])] == pytest.approx(1.0, abs=1e-6)


def test_articulation_holds_in_every_jakobs_mode():
    """The two carbodies' material points at each articulation move alike in every mode."""
    bodies, springs, joints = jakobs_set()
    _, modes = exudyn_modes(bodies, springs, joints)
    com = {b.name: np.asarray(b.position) for b in bodies}
    for j in joints:
        disp = []
        for name in (j.body_a, j.body_b):
            u = modes.vectors[[modes.row(name, d) for d in ("x", "y", "z")]]
            th = modes.vectors[[modes.row(name, d) for d in ("roll", "pitch", "yaw")]]
            disp.append(u + np.cross(th.T, np.asarray(j.point) - com[name]).T)
        assert np.abs(disp[0] - disp[1]).max() < 1e-9 * np.abs(disp[0]).max()


@pytest.mark.parametrize("build", [conventional_car, jakobs_set], ids=["conventional", "jakobs3"])
def test_vehicle_damped_eigenvalues_equal_the_hand_built_linear_model(build):
    """With the suspension dampers: the same complex eigenvalues, paired one to one."""
    from scipy.optimize import linear_sum_assignment
    lam = exudyn_damped_eigenvalues(*build())
    ref = reference_damped_eigenvalues(*build())
    assert len(lam) == len(ref)
    # the dampers do act: some mode is damped by more than 5 %
    assert (-lam.real / np.abs(lam)).max() > 0.05
    dist = np.abs(lam[:, None] - ref[None, :])
    rows, cols = linear_sum_assignment(dist)
    assert np.all(dist[rows, cols] <= RTOL * np.abs(ref[cols]))


def test_modes_are_paired_by_shape_not_by_order():
    """Shuffled reference modes are paired back to Exudyn's by shape: every separated mode
    to its own (MAC ~ 1, same frequency), a degenerate cluster's members among themselves."""
    bodies, springs, joints = jakobs_set()
    freqs, modes = exudyn_modes(bodies, springs, joints)
    ref_freqs, ref_modes = reference_modes(bodies, springs, joints)
    shuffle = np.random.default_rng(7).permutation(len(ref_freqs))
    partner, macs = pair_modes(modes.vectors, ref_modes.vectors[:, shuffle])
    paired = ref_freqs[shuffle][partner]
    alone = separated(freqs)
    assert 10 < alone.sum() < len(freqs)
    assert macs[alone] == pytest.approx(1.0, abs=1e-6)
    assert paired[alone] == pytest.approx(freqs[alone], rel=RTOL)
    assert paired == pytest.approx(freqs, rel=1e-3)
