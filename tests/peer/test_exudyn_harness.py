"""The Exudyn peer-check harness against closed forms and a hand-built reduced eigenproblem.

Before the harness may judge raildyn's suspension modes it must reproduce, to 1e-6 relative,
the frequencies that follow from the equations of motion written by hand: a body on four
vertical springs (bounce, roll, pitch), a two-mass chain, two bodies articulated by a
spherical joint. See tests/peer/README.md.
"""

import numpy as np
import pytest

pytest.importorskip("exudyn")

from tests.peer.exudyn_model import (Body, Joint, Spring, exudyn_damped_eigenvalues,
                                     exudyn_modes, mac)
from tests.peer.linear_reference import reference_modes

RTOL = 1e-6
TWO_PI = 2.0 * np.pi

# a carbody-like body: mass [kg], principal inertias [kg m^2], centre of mass [m]
MASS = 32000.0
INERTIA = (56800.0, 1.97e6, 1.96e6)
COM = (0.0, 0.0, 1.8)
K_Z = 0.43e6        # vertical stiffness of each of the four springs [N/m]
HALF_C = 1.23       # lateral semi-spacing c of the springs [m]
HALF_L = 9.5        # longitudinal semi-spacing L of the springs [m]
SPRING_Z = 0.95     # height of the spring ends [m] (below the centre of mass)


def four_springs(k_y: float = 0.0) -> list[Spring]:
    """Springs from the body to ground at x = +-L, y = +-c, vertical stiffness K_Z."""
    return [Spring(f"s{i:+d}{j:+d}", "car", (i * HALF_L, j * HALF_C, SPRING_Z), None,
                   (i * HALF_L, j * HALF_C, SPRING_Z), (0.0, k_y, K_Z))
            for i in (-1, 1) for j in (-1, 1)]


def test_body_on_four_vertical_springs_bounce_roll_pitch():
    """Bounce sqrt(4k/m), roll sqrt(4kc^2/Ixx), pitch sqrt(4kL^2/Iyy), uncoupled modes."""
    body = Body("car", MASS, INERTIA, COM, frozenset({"x", "y", "yaw"}))
    freqs, modes = exudyn_modes([body], four_springs())
    expected = {"z": np.sqrt(4 * K_Z / MASS),
                "roll": np.sqrt(4 * K_Z * HALF_C**2 / INERTIA[0]),
                "pitch": np.sqrt(4 * K_Z * HALF_L**2 / INERTIA[1])}
    assert modes.n_zero_modes == 0
    assert len(freqs) == 3
    for j, f in enumerate(freqs):
        dof = modes.dominant(j)[1]
        assert f == pytest.approx(expected[dof] / TWO_PI, rel=RTOL), dof
        # a pure motion: mass-normalised, every other entry zero
        v = modes.vectors[:, j]
        i = modes.row("car", dof)
        m_i = MASS if dof == "z" else INERTIA[("roll", "pitch").index(dof)]
        assert abs(v[i]) == pytest.approx(1 / np.sqrt(m_i), rel=RTOL)
        assert np.abs(np.delete(v, i)).max() < 1e-9 * abs(v[i])
    assert sorted(modes.dominant(j)[1] for j in range(3)) == ["pitch", "roll", "z"]


def test_free_directions_are_reported_as_excluded_zero_modes():
    """Vertical springs only and x held: lateral and yaw are rigid-body modes (2 excluded)."""
    body = Body("car", MASS, INERTIA, COM, frozenset({"x"}))
    freqs, modes = exudyn_modes([body], four_springs())
    assert modes.n_zero_modes == 2
    assert np.all(modes.zero_frequencies_hz < 1e-3)
    assert freqs == pytest.approx(np.sort([np.sqrt(4 * K_Z * HALF_C**2 / INERTIA[0]),
                                           np.sqrt(4 * K_Z / MASS),
                                           np.sqrt(4 * K_Z * HALF_L**2 / INERTIA[1])])
                                  / TWO_PI, rel=RTOL)


def test_held_dofs_are_held_exactly():
    """Holding every DOF leaves no mode; holding all but z leaves the bounce alone."""
    springs = four_springs(k_y=1e5)
    freqs, modes = exudyn_modes([Body("car", MASS, INERTIA, COM, frozenset(
        {"x", "y", "z", "roll", "pitch", "yaw"}))], springs)
    assert len(freqs) == 0 and modes.n_zero_modes == 0
    freqs, modes = exudyn_modes([Body("car", MASS, INERTIA, COM, frozenset(
        {"x", "y", "roll", "pitch", "yaw"}))], springs)
    assert freqs == pytest.approx([np.sqrt(4 * K_Z / MASS) / TWO_PI], rel=RTOL)
    assert np.abs(np.delete(modes.vectors[:, 0], modes.row("car", "z"))).max() < 1e-12


def test_gravity_roll_of_a_body_above_its_springs():
    """Lateral held: roll stiffness 4 k_z c^2 + 4 k_y h^2 - m g h, h = height above springs.

    The vertical spring forces (preload m g / 4 each, fixed direction) act h below the centre
    of mass and give the destabilising -m g h; the bounce does not change.
    """
    k_y, g = 0.16e6, 9.81
    h = COM[2] - SPRING_Z
    body = Body("car", MASS, INERTIA, COM, frozenset({"x", "y", "pitch", "yaw"}))
    for gravity in (0.0, g):
        freqs, _ = exudyn_modes([body], four_springs(k_y), gravity=gravity)
        k_roll = 4 * K_Z * HALF_C**2 + 4 * k_y * h**2 - MASS * gravity * h
        assert freqs == pytest.approx(np.sort([np.sqrt(k_roll / INERTIA[0]),
                                               np.sqrt(4 * K_Z / MASS)]) / TWO_PI, rel=RTOL)


def test_rotational_springs_to_ground_and_between_bodies():
    """Roll and yaw on rotational springs only: sqrt(k_roll/Ixx), sqrt(k_yaw/Izz); two bodies
    coupled by a torsion spring k_t in roll, one held: sqrt(k_t/Ixx) of the other."""
    held = frozenset({"x", "y", "z", "pitch"})
    k_roll, k_yaw = 2.0e6, 5.0e6
    body = Body("car", MASS, INERTIA, COM, held)
    spring = Spring("bar", "car", COM, None, COM, (0.0, 0.0, 0.0),
                    rotational_stiffness=(k_roll, 0.0, k_yaw))
    freqs, _ = exudyn_modes([body], [spring])
    assert freqs == pytest.approx(np.sort([np.sqrt(k_roll / INERTIA[0]),
                                           np.sqrt(k_yaw / INERTIA[2])]) / TWO_PI, rel=RTOL)
    all_but_roll = frozenset({"x", "y", "z", "pitch", "yaw"})
    frame = Body("frame", 2615.0, (1722.0, 1476.0, 3067.0), (9.5, 0.0, 0.6),
                 all_but_roll | {"roll"})
    pair = [frame, Body("car", MASS, INERTIA, COM, all_but_roll)]
    torsion = Spring("antiroll", "frame", (9.5, 0.0, 0.9), "car", (9.5, 0.0, 0.9),
                     (0.0, 0.0, 0.0), rotational_stiffness=(k_roll, 0.0, 0.0))
    freqs, _ = exudyn_modes(pair, [torsion])
    assert freqs == pytest.approx([np.sqrt(k_roll / INERTIA[0]) / TWO_PI], rel=RTOL)


def test_damped_bounce():
    """Bounce with four dampers c: lambda = -zeta w + i w sqrt(1 - zeta^2),
    w^2 = 4k/m, zeta = 4c / (2 sqrt(4 k m))."""
    c = 20e3
    body = Body("car", MASS, INERTIA, COM, frozenset({"x", "y", "roll", "pitch", "yaw"}))
    springs = [Spring(s.name, "car", s.point_a, None, s.point_b, s.stiffness,
                      damping=(0.0, 0.0, c)) for s in four_springs()]
    lam = exudyn_damped_eigenvalues([body], springs)
    w = np.sqrt(4 * K_Z / MASS)
    zeta = 4 * c / (2 * np.sqrt(4 * K_Z * MASS))
    assert lam == pytest.approx([complex(-zeta * w, w * np.sqrt(1 - zeta**2))], rel=RTOL)


def test_two_masses_in_series():
    """ground -k1- m1 -k2- m2 (vertical): m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0."""
    m1, m2, k1, k2 = 2615.0, 32000.0, 4.9e6, 0.86e6
    held = frozenset({"x", "y", "roll", "pitch", "yaw"})
    bodies = [Body("frame", m1, (1722.0, 1476.0, 3067.0), (0.0, 0.0, 0.6), held),
              Body("car", m2, INERTIA, COM, held)]
    springs = [Spring("primary", "frame", (0.0, 0.0, 0.4), None, (0.0, 0.0, 0.4),
                      (0.0, 0.0, k1)),
               Spring("secondary", "frame", (0.0, 0.0, 0.9), "car", (0.0, 0.0, 1.0),
                      (0.0, 0.0, k2))]
    freqs, modes = exudyn_modes(bodies, springs)
    w2 = np.sort(np.roots([m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2]).real)
    assert freqs == pytest.approx(np.sqrt(w2) / TWO_PI, rel=RTOL)
    # amplitude ratio z2 / z1 = k2 / (k2 - m2 w^2) (second row of (K - w^2 M) v = 0)
    for j, w2_j in enumerate(w2):
        v = modes.vectors[:, j]
        ratio = v[modes.row("car", "z")] / v[modes.row("frame", "z")]
        assert ratio == pytest.approx(k2 / (k2 - m2 * w2_j), rel=RTOL)


def _articulated_pair(a=7.0, b=9.0, k_a=0.8e6, k_b=1.1e6):
    """Bodies A (centre of mass a behind the joint) and B (b ahead), vertical springs at the
    far ends (2a behind, 2b ahead), the joint at x = 0 at the centres' height."""
    held = frozenset({"x", "y", "roll", "yaw"})
    z = 1.8
    bodies = [Body("A", 30000.0, (5e4, 1.6e6, 1.6e6), (-a, 0.0, z), held),
              Body("B", 42000.0, (6e4, 2.6e6, 2.6e6), (b, 0.0, z), held)]
    springs = [Spring("sA", "A", (-2 * a, 0.0, z), None, (-2 * a, 0.0, z), (0.0, 0.0, k_a)),
               Spring("sB", "B", (2 * b, 0.0, z), None, (2 * b, 0.0, z), (0.0, 0.0, k_b))]
    joints = [Joint("articulation", "A", "B", (0.0, 0.0, z))]
    return bodies, springs, joints


def test_spherical_joint_against_hand_reduced_eigenproblem():
    """Minimal coordinates (z_J, pitch_A, pitch_B), z_J the joint's rise, written by hand.

    A point at longitudinal offset d from the joint moves vertically by z_J - theta d, so
    (z_A, z_B) = (z_J + a theta_A, z_J - b theta_B), spring ends z_J + 2a theta_A and
    z_J - 2b theta_B: M_r = T^T M T, K_r = k_A t_A t_A^T + k_B t_B t_B^T.
    """
    a, b, k_a, k_b = 7.0, 9.0, 0.8e6, 1.1e6
    bodies, springs, joints = _articulated_pair(a, b, k_a, k_b)
    freqs, modes = exudyn_modes(bodies, springs, joints)
    # rows: z_A, pitch_A, z_B, pitch_B; columns: z_J, pitch_A, pitch_B
    t = np.array([[1.0, a, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, -b], [0.0, 0.0, 1.0]])
    m_full = np.diag([bodies[0].mass, bodies[0].inertia[1], bodies[1].mass,
                      bodies[1].inertia[1]])
    t_a, t_b = np.array([1.0, 2 * a, 0.0]), np.array([1.0, 0.0, -2 * b])
    k_r = k_a * np.outer(t_a, t_a) + k_b * np.outer(t_b, t_b)
    import scipy.linalg
    w2, w = scipy.linalg.eigh(k_r, t.T @ m_full @ t)
    # three coordinates, two springs: one mechanism (the joint rises, each body pivoting on
    # its spring) is a zero mode; the two others are the reduced 2-DOF problem
    assert w2[0] < 1e-9 * w2[1]
    w2, w = w2[1:], w[:, 1:]
    assert modes.n_zero_modes == 1
    assert freqs == pytest.approx(np.sqrt(w2) / TWO_PI, rel=RTOL)
    # mode shapes: same as T w in (z_A, pitch_A, z_B, pitch_B)
    rows = [modes.row(n, d) for n, d in (("A", "z"), ("A", "pitch"), ("B", "z"), ("B", "pitch"))]
    assert np.diag(mac(modes.vectors[rows], t @ w)) == pytest.approx(1.0, abs=1e-9)
    # the joint is kept: both bodies' material points at x = 0 move alike in every mode
    z_joint_a = modes.vectors[rows[0]] - a * modes.vectors[rows[1]]
    z_joint_b = modes.vectors[rows[2]] + b * modes.vectors[rows[3]]
    assert np.abs(z_joint_a - z_joint_b).max() < 1e-9 * np.abs(z_joint_a).max()


def test_gravity_with_a_joint_is_refused():
    """Exudyn's linearisation omits joint-reaction geometric stiffness: refuse, not mislead."""
    bodies, springs, joints = _articulated_pair()
    with pytest.raises(NotImplementedError, match="geometric stiffness"):
        exudyn_modes(bodies, springs, joints, gravity=9.81)


def test_general_3d_pair_against_numpy_linear_model():
    """Offsets in all three axes, rotational springs, a joint off the centres' height:
    Exudyn equals the hand-built linear model (tests/peer/linear_reference.py)."""
    bodies = [Body("a", 1000.0, (300.0, 500.0, 700.0), (-2.0, 0.1, 1.0), frozenset({"x"})),
              Body("b", 1500.0, (400.0, 800.0, 600.0), (2.5, -0.2, 1.3))]
    springs = [Spring("sa", "a", (-4.0, 0.3, 0.5), None, (-4.0, 0.3, 0.5), (1e5, 2e5, 3e5),
                      rotational_stiffness=(1e4, 2e4, 3e4)),
               Spring("sb", "b", (5.0, -0.5, 0.7), None, (5.0, -0.5, 0.7), (2e5, 1e5, 4e5)),
               Spring("sab", "a", (0.0, 0.8, 1.5), "b", (0.1, 0.8, 1.4), (5e4, 6e4, 7e4),
                      rotational_stiffness=(3e4, 1e4, 2e4)),
               Spring("sb2", "b", (3.0, 0.9, 0.2), None, (3.0, 0.9, 0.2), (0.0, 1e5, 2e5))]
    joints = [Joint("j", "a", "b", (0.2, 0.0, 1.8))]
    freqs, modes = exudyn_modes(bodies, springs, joints)
    ref_freqs, ref_modes = reference_modes(bodies, springs, joints)
    assert len(freqs) == 6 + 5 - 3
    assert freqs == pytest.approx(ref_freqs, rel=RTOL)
    assert np.diag(mac(modes.vectors, ref_modes.vectors)) == pytest.approx(1.0, abs=1e-9)


def test_mappings_are_accepted_and_bad_input_is_named():
    body = {"name": "car", "mass": MASS, "inertia": INERTIA, "position": COM,
            "fixed_dofs": {"x", "y", "yaw"}}
    springs = [dict(name=s.name, body_a=s.body_a, point_a=s.point_a, body_b=None,
                    point_b=s.point_b, stiffness=s.stiffness) for s in four_springs()]
    freqs, _ = exudyn_modes([body], springs)
    assert freqs[1] == pytest.approx(np.sqrt(4 * K_Z / MASS) / TWO_PI, rel=RTOL)
    with pytest.raises(ValueError, match="fixed_dofs.*'spin'"):
        exudyn_modes([dict(body, fixed_dofs={"spin"})], springs)
    with pytest.raises(ValueError, match="'bogie' not among"):
        exudyn_modes([body], [Spring("s", "car", (0, 0, 0), "bogie", (0, 0, 0), (1, 1, 1))])
    with pytest.raises(ValueError, match="mass must be > 0"):
        exudyn_modes([dict(body, mass=0.0)], springs)
