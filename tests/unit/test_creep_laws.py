"""Creep-force laws (raildyn.contact.creep) and contact creepages (raildyn.contact.creepage).

Properties checked: small-creepage limit = Kalker's linear theory (thesis §3.3.3.1), saturation
to μN (Coulomb), oddness / mirror symmetry and opposition to the creepage (Kalker's convention),
the independent-wheel option, the registry, and calls from numba-compiled code.
"""

import math

import numba
import numpy as np
import pytest

from raildyn.contact.creep import (CREEP_LAWS, creep_forces, fastsim, get_creep_law,
                                   johnson_vermeulen, kalker_linear, polach, shen_hedrick_elkins)
from raildyn.contact.creepage import contact_creepages, wheelset_creepages
from raildyn.contact.kalker import creep_coefficients
from raildyn.errors import InputError

A, B, N, G, NU, MU = 6.0e-3, 4.5e-3, 8.0e4, 8.0e10, 0.28, 0.3
FINE = dict(nx=400, ny=400, grid_scale=1.0)   # FASTSIM grid for converged small-creepage slopes
SATURATING = ("johnson-vermeulen", "shen-hedrick-elkins", "shen-hedrick-elkins-no-spin-moment",
              "fastsim", "polach")


def _call(name, xi, eta, spin, **kw):
    return CREEP_LAWS[name](xi, eta, spin, N, A, B, G, NU, MU, **kw)


def test_registry_and_lookup():
    assert set(CREEP_LAWS) == {"kalker-linear", "johnson-vermeulen", "shen-hedrick-elkins",
                               "shen-hedrick-elkins-no-spin-moment", "fastsim", "polach"}
    assert get_creep_law("shen_hedrick_elkins") is shen_hedrick_elkins
    assert get_creep_law("Polach") is polach

    def mine(*args):
        return 1.0, 2.0, 3.0

    assert get_creep_law(mine) is mine
    with pytest.raises(InputError) as err:
        get_creep_law("she")
    for name in CREEP_LAWS:
        assert name in str(err.value)
    with pytest.raises(InputError, match="nx"):
        creep_forces("polach", 1e-3, 0, 0, N, A, B, G, NU, MU, nx=3)


def test_kalker_linear_formulae():
    f11, f22, f23, f33 = creep_coefficients(A, B, G, NU)
    x, t, m = kalker_linear(1e-3, 2e-3, 0.1, N, A, B, G, NU)
    assert (x, t, m) == pytest.approx((-f11 * 1e-3, -f22 * 2e-3 - f23 * 0.1,
                                       f23 * 2e-3 - f33 * 0.1), rel=1e-12)
    x7, t7, m7 = kalker_linear(1e-3, 2e-3, 0.1, N, A, B, G, NU, correction=0.7)
    assert (x7, t7, m7) == pytest.approx((0.7 * x, 0.7 * t, 0.7 * m), rel=1e-12)


@pytest.mark.parametrize("name", SATURATING)
def test_small_creepage_limit_is_kalker_linear(name):
    kw = FINE if name == "fastsim" else {}
    # FASTSIM's first-order marching converges as dx: 0.3 % on a 400 x 400 grid
    rtol = 1e-2 if name == "fastsim" else 1e-4
    x_lin = kalker_linear(1e-7, 0, 0, N, A, B, G, NU)[0]
    t_lin = kalker_linear(0, 1e-7, 0, N, A, B, G, NU)[1]
    ts_lin = kalker_linear(0, 0, 1e-5, N, A, B, G, NU)[1]
    assert _call(name, 1e-7, 0, 0, **kw)[0] == pytest.approx(x_lin, rel=rtol)
    assert _call(name, 0, 1e-7, 0, **kw)[1] == pytest.approx(t_lin, rel=rtol)
    if name != "johnson-vermeulen":            # JV has no spin term in T
        assert _call(name, 0, 0, 1e-5, **kw)[1] == pytest.approx(ts_lin, rel=rtol)
    if name not in ("fastsim", "shen-hedrick-elkins-no-spin-moment"):
        # FASTSIM's M follows from its own tractions; DYTSI's law has none
        m_lin = kalker_linear(0, 1e-7, 1e-5, N, A, B, G, NU)[2]
        assert _call(name, 0, 1e-7, 1e-5)[2] == pytest.approx(m_lin, rel=rtol)


@pytest.mark.parametrize("name", SATURATING)
def test_saturation_to_mu_n(name):
    for xi, eta, spin in [(0.05, 0.0, 0.0), (0.0, 0.08, 0.0), (0.03, -0.04, 0.5)]:
        x, t, _ = _call(name, xi, eta, spin)
        rtol = 1e-2 if name == "polach" else 1e-3   # Polach approaches μN like arctan
        assert math.hypot(x, t) == pytest.approx(MU * N, rel=rtol)


@pytest.mark.parametrize("name", ["johnson-vermeulen", "shen-hedrick-elkins", "fastsim"])
def test_traction_never_exceeds_mu_n(name):
    rng = np.random.default_rng(7)
    for xi, eta, spin in zip(rng.normal(0, 3e-3, 40), rng.normal(0, 3e-3, 40), rng.normal(0, 2.0, 40)):
        x, t, _ = _call(name, xi, eta, spin, nx=20, ny=20) if name == "fastsim" else _call(name, xi, eta, spin)
        assert math.hypot(x, t) <= MU * N * (1 + 1e-12)


@pytest.mark.parametrize("name", list(CREEP_LAWS))
def test_signs_and_symmetry(name):
    xi, eta, spin = 1.2e-3, -0.8e-3, 0.6
    x, t, m = _call(name, xi, eta, spin)
    # oddness: reversing every creepage reverses every force
    assert _call(name, -xi, -eta, -spin) == pytest.approx((-x, -t, -m), rel=1e-9, abs=1e-9)
    # mirror about the x-z plane: (ξx, ξy, ξsp) -> (ξx, -ξy, -ξsp) gives (X, -T, -M)
    assert _call(name, xi, -eta, -spin) == pytest.approx((x, -t, -m), rel=1e-9, abs=1e-9)
    # force opposes creepage (pure components)
    assert _call(name, 1e-3, 0, 0)[0] < 0
    assert _call(name, 0, 1e-3, 0)[1] < 0


@pytest.mark.parametrize("name", list(CREEP_LAWS))
def test_independent_wheel(name):
    x, t, m = _call(name, 2e-3, 1e-3, 0.3, independent_wheel=True)
    assert x == 0.0
    assert (t, m) == pytest.approx(_call(name, 0.0, 1e-3, 0.3)[1:], rel=1e-9)


@pytest.mark.parametrize("name", list(CREEP_LAWS))
def test_lift_off_gives_zero(name):
    assert CREEP_LAWS[name](1e-3, 1e-3, 0.1, 0.0, 0.0, 0.0, G, NU, MU) == (0.0, 0.0, 0.0)


def test_polach_reduction_factors_and_falling_friction():
    lin = kalker_linear(1e-7, 0, 0, N, A, B, G, NU)[0]
    # initial slope reduced by (k_A + k_S) / 2 (Polach 2005)
    x = polach(1e-7, 0, 0, N, A, B, G, NU, MU, k_a=0.6, k_s=0.2)[0]
    assert x == pytest.approx(0.4 * lin, rel=1e-6)
    # falling friction: at large slip velocity the force tends to A μ0 N
    x_big = polach(5.0, 0, 0, N, A, B, G, NU, MU, friction_ratio=0.4, friction_decay=0.6, speed=30.0)[0]
    assert -x_big == pytest.approx(0.4 * MU * N, rel=1e-3)
    with pytest.raises(InputError, match="speed"):
        polach(1e-3, 0, 0, N, A, B, G, NU, MU, friction_ratio=0.4, friction_decay=0.6)
    with pytest.raises(InputError):
        polach(1e-3, 0, 0, N, A, B, G, NU, MU, k_a=0.3, k_s=0.5)


def test_bad_common_input():
    with pytest.raises(InputError) as err:
        shen_hedrick_elkins(1e-3, 0, 0, -5.0, A, B, G, NU, MU)
    assert err.value.path == "normal_force"
    with pytest.raises(InputError) as err:
        johnson_vermeulen(math.nan, 0, 0, N, A, B, G, NU, MU)
    assert err.value.path == "xi"
    with pytest.raises(InputError) as err:
        fastsim(1e-3, 0, 0, N, A, B, G, NU, 0.0)
    assert err.value.path == "mu"


@numba.njit
def _loop_she(law, n):
    acc = 0.0
    for i in range(n):
        x, t, m = law(1e-3 * (i % 7), 5e-4, 0.1, 8.0e4, 6.0e-3, 4.5e-3, 8.0e10, 0.28, 0.3, 1.0, False)
        acc += x + t + m
    return acc


def test_compiled_core_callable_from_numba():
    law = shen_hedrick_elkins.compiled
    total = _loop_she(law, 7)
    expected = sum(sum(shen_hedrick_elkins(1e-3 * i, 5e-4, 0.1, N, A, B, G, NU, MU)) for i in range(7))
    assert total == pytest.approx(expected, rel=1e-12)


# --- creepages from kinematics (thesis §5.3.3) ------------------------------------------------

V, R0, E0, GAMMA = 50.0, 0.45, 0.75, 0.05


def test_centred_rolling_has_only_conicity_spin():
    for side in (1, -1):
        xi, eta, spin = contact_creepages(V, 0, 0, 0, 0, GAMMA, R0, E0, side, nominal_radius=R0)
        assert xi == pytest.approx(0, abs=1e-15)
        assert eta == pytest.approx(0, abs=1e-15)
        # left wheel ξsp = -sin γ / r0, right wheel +sin γ / r0 (mirror)
        assert spin == pytest.approx(-side * math.sin(GAMMA) / R0, rel=1e-12)


def test_classical_linear_creepages():
    u_dot, psi, psi_dot, r_left = 0.02, 1e-3, 0.01, R0 + 0.002
    xi, eta, spin = contact_creepages(V, u_dot, psi, psi_dot, 0.0, GAMMA, r_left, E0, 1,
                                      nominal_radius=R0)
    assert xi == pytest.approx(1 - r_left / R0 - E0 * psi_dot / V, rel=1e-12)
    assert eta == pytest.approx(math.cos(GAMMA) * (u_dot / V - psi), rel=1e-12)
    assert spin == pytest.approx((psi_dot * math.cos(GAMMA) - V / R0 * math.sin(GAMMA)) / V, rel=1e-12)


def test_wheelset_mirror_symmetry_and_independent_default():
    # a wheelset displaced symmetrically: yawing left gives equal lateral creepage on both wheels
    out = wheelset_creepages(V, 0.0, 2e-3, 0.0, 0.0, (GAMMA, GAMMA), (R0, R0), (E0, E0))
    assert out[0, 1] == pytest.approx(out[1, 1], rel=1e-12)
    assert out[0, 2] == pytest.approx(-out[1, 2], rel=1e-12)
    assert out[:, 0] == pytest.approx([0.0, 0.0], abs=1e-15)   # Ω = V/r_i: no longitudinal creep
    with pytest.raises(InputError, match="side"):
        contact_creepages(V, 0, 0, 0, 0, GAMMA, R0, E0, 0)
    with pytest.raises(InputError, match="speed"):
        contact_creepages(0.0, 0, 0, 0, 0, GAMMA, R0, E0, 1)


def test_roll_rate_moves_the_contact_point_laterally():
    # roll about x (left side up) moves the lowest point of each wheel to the left by θ̇ r and
    # vertically by θ̇ y_c; its component along the contact-plane lateral axis enters ξy
    theta_dot = 0.05
    for side in (1, -1):
        _, eta, _ = contact_creepages(V, 0, 0, 0, theta_dot, GAMMA, R0, E0, side)
        g = side * GAMMA
        expected = (math.cos(g) * theta_dot * R0 + math.sin(g) * theta_dot * side * E0) / V
        assert eta == pytest.approx(expected, rel=1e-12)


def _rigid_body_creepages(V, u_dot, psi, psi_dot, theta_dot, w_dot, theta, gamma, r, e, side,
                          omega):
    # independent derivation with rotation matrices, all in the track frame: contact point
    # R = Rx(θ)(0, y_c, -r), ω = θ̇ x̂ + Ω Rx(θ) ŷ + ψ̇ ẑ, v = v_centre + ω × R, projected on
    # the contact frame tilted by side·γ from the track plane
    c, s = math.cos(theta), math.sin(theta)
    rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    R = rx @ np.array([0.0, side * e, -r])
    w = np.array([theta_dot, 0, psi_dot]) + omega * (rx @ np.array([0.0, 1.0, 0.0]))
    v = np.array([V, u_dot - V * psi, w_dot]) + np.cross(w, R)
    gs = side * gamma
    t2 = np.array([0.0, math.cos(gs), math.sin(gs)])
    n = np.array([0.0, -math.sin(gs), math.cos(gs)])
    return v[0] / V, v @ t2 / V, w @ n / V


@pytest.mark.parametrize("side", [1, -1])
def test_creepages_with_roll_in_one_frame(side):
    # regression: γ (track frame) was combined with the rolled axle's Ω, an error Ωθ/V in the
    # spin; with θ the spin is -Ω sin(γ_s - θ)/V, here checked against a rigid-body derivation
    theta, gamma, r, e = 4e-3, 0.12, 0.452, 0.74
    omega = V / 0.45
    args = (V, 0.03, 1.5e-3, 0.02, 0.04, 0.01, theta, gamma, r, e, side, omega)
    xi, eta, spin = contact_creepages(V, 0.03, 1.5e-3, 0.02, 0.04, gamma, r, e, side,
                                      wheel_spin=omega, vertical_velocity=0.01, roll=theta)
    np.testing.assert_allclose((xi, eta, spin), _rigid_body_creepages(*args), rtol=1e-12,
                               atol=1e-15)
    # pure rolling, no yaw: the spin is -side·Ω sin(γ - side·θ)/V exactly
    _, _, sp = contact_creepages(V, 0, 0, 0, 0, gamma, r, e, side, wheel_spin=omega, roll=theta)
    assert sp == pytest.approx(-side * omega * math.sin(gamma - side * theta) / V, rel=1e-13)
    # and θ = 0 (default) keeps the previous formulas
    assert contact_creepages(V, 0, 0, 0, 0, gamma, r, e, side, wheel_spin=omega)[2] == \
        pytest.approx(-side * omega * math.sin(gamma) / V, rel=1e-13)


def test_she_without_spin_moment_is_dytsis():
    """DYTSI's creep forces: Shen–Hedrick–Elkins' X and T exactly, no spin moment; the
    kernels' dispatch by number (LAW_IDS) gives the same."""
    from raildyn.contact.creep import LAW_IDS, creep_forces_by_id
    law = CREEP_LAWS["shen-hedrick-elkins-no-spin-moment"]
    for xi, eta, spin in [(1e-4, -2e-4, 0.3), (2e-3, 1e-3, -0.5), (0.03, -0.04, 0.5)]:
        x, t, m = law(xi, eta, spin, N, A, B, G, NU, MU, correction=0.8)
        xs, ts, ms = shen_hedrick_elkins(xi, eta, spin, N, A, B, G, NU, MU, correction=0.8)
        assert (x, t, m) == (xs, ts, 0.0) and ms != 0.0
        assert creep_forces_by_id(LAW_IDS["shen-hedrick-elkins-no-spin-moment"], xi, eta,
                                  spin, N, A, B, G, NU, MU, 0.8, False) == (x, t, 0.0)
