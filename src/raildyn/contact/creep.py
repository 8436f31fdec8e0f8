"""Tangential wheel–rail creep-force laws (thesis §3.3.3).

Every law is a pure function with the common leading parameters

    law(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu, *law_parameters)
        -> (X, T, M)

* ``xi``, ``eta`` [-]: longitudinal and lateral creepages ξx, ξy; ``spin`` [1/m]: spin creepage ξsp;
* ``normal_force`` N [N]; ``a``, ``b`` [m]: Hertz semi-axes in the rolling / lateral direction;
* ``shear_modulus`` G [Pa]; ``nu`` ν [-]; ``mu`` μ [-] (Coulomb friction coefficient);
* X [N] longitudinal and T [N] lateral force, M [N·m] spin moment about the contact normal.

Sign convention (Kalker's, used by CONTACT): creepages are the velocity of the wheel material
relative to the rail at the contact point divided by the speed V, and the forces are those the
rail exerts on the wheel, so in the linear regime X = -f11 ξx, T = -f22 ξy - f23 ξsp,
M = f23 ξy - f33 ξsp (thesis §3.3.3.1): the force opposes the creepage.

Each law has a ``numba.njit`` compiled core (the attribute ``.compiled`` of the public function,
taking every parameter positionally) that the simulation kernel can call without Python
overhead; the public function checks its input and raises :class:`raildyn.errors.InputError`.
All laws return zeros when N <= 0 or a, b <= 0 (wheel lift-off). ``independent_wheel=True``
(an independent, freely rotating wheel: f11 = 0, docs/design.md §5) ignores ξx and returns X = 0.

The registry :data:`CREEP_LAWS` maps the names ``kalker-linear``, ``johnson-vermeulen``,
``shen-hedrick-elkins``, ``shen-hedrick-elkins-no-spin-moment`` (DYTSI's: M = 0), ``fastsim``,
``polach`` to the laws; :func:`get_creep_law` takes a name
or a callable.
"""

from __future__ import annotations

import math
from typing import Callable

import numba

from ..errors import InputError
from ..spec.schema import check_number
from .kalker import creep_coefficients_from_nb, kalker_coefficients_nb

__all__ = [
    "CREEP_LAWS",
    "get_creep_law",
    "kalker_linear",
    "johnson_vermeulen",
    "shen_hedrick_elkins",
    "shen_hedrick_elkins_no_spin_moment",
    "fastsim",
    "polach",
]


# ---------------------------------------------------------------------------------------------
# compiled cores


@numba.njit(cache=True)
def _kalker_linear_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b, shear_modulus,
                        correction, independent_wheel):
    f11, f22, f23, f33 = creep_coefficients_from_nb(c11, c22, c23, c33, a, b, shear_modulus,
                                                    correction)
    x = 0.0 if independent_wheel else -f11 * xi
    t = -f22 * eta - f23 * spin
    m = f23 * eta - f33 * spin
    return x, t, m


@numba.njit(cache=True)
def _kalker_linear_nb(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                      correction, independent_wheel):
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    return _kalker_linear_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b,
                               shear_modulus, correction, independent_wheel)


@numba.njit(cache=True)
def _saturate_jv(ex, ey, normal_force, a, b, shear_modulus, mu):
    """Johnson–Vermeulen saturation of the vector e = (C11 ξx, C22 ξy + ...)."""
    emag = math.sqrt(ex * ex + ey * ey)
    if emag == 0.0:
        return 0.0, 0.0
    u = emag * a * b * shear_modulus / (3.0 * mu * normal_force)  # = |e| / (π β)
    if u < 1.0:
        q = 1.0 - u
        f = mu * normal_force * (1.0 - q * q * q)
    else:
        f = mu * normal_force
    return -f * ex / emag, -f * ey / emag


@numba.njit(cache=True)
def _saturated_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b, shear_modulus, mu,
                    correction, independent_wheel, spin_in_lateral):
    """Johnson–Vermeulen (``spin_in_lateral`` False) or Shen–Hedrick–Elkins (True: the spin
    term √(ab) C23 ξsp joins the lateral creepage before saturation) from Kalker's C_ij."""
    c11 *= correction
    c22 *= correction
    c23 *= correction
    c33 *= correction
    ab = a * b
    sab = math.sqrt(ab)
    ex = 0.0 if independent_wheel else c11 * xi
    ey = c22 * eta + sab * c23 * spin if spin_in_lateral else c22 * eta
    x, t = _saturate_jv(ex, ey, normal_force, a, b, shear_modulus, mu)
    m = shear_modulus * ab * sab * (c23 * eta - sab * c33 * spin)
    return x, t, m


@numba.njit(cache=True)
def _johnson_vermeulen_nb(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                          correction, independent_wheel):
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    return _saturated_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b,
                           shear_modulus, mu, correction, independent_wheel, False)


@numba.njit(cache=True)
def _shen_hedrick_elkins_nb(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                            correction, independent_wheel):
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    return _saturated_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b,
                           shear_modulus, mu, correction, independent_wheel, True)


@numba.njit(cache=True)
def _she_no_spin_moment_nb(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                           correction, independent_wheel):
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    x, t, _ = _saturated_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b,
                              shear_modulus, mu, correction, independent_wheel, True)
    return x, t, 0.0


@numba.njit(cache=True)
def _fastsim_nb(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                nx, ny, grid_scale, independent_wheel):
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    return _fastsim_core(c11, c22, c23, xi, eta, spin, normal_force, a, b, shear_modulus, mu,
                         nx, ny, grid_scale, independent_wheel)


@numba.njit(cache=True)
def _fastsim_core(c11, c22, c23, xi, eta, spin, normal_force, a, b, shear_modulus, mu,
                  nx, ny, grid_scale, independent_wheel):
    g = shear_modulus
    l1 = 8.0 * a / (3.0 * c11 * g)
    l2 = 8.0 * a / (3.0 * c22 * g)
    l3 = math.pi * a * math.sqrt(a / b) / (4.0 * c23 * g)
    if independent_wheel:
        xi = 0.0
    dx = 2.0 * grid_scale * a / nx
    dy = 2.0 * grid_scale * b / ny
    da = dx * dy
    pmax = 2.0 * normal_force / (math.pi * a * b)  # parabolic pressure of the simplified theory
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        y = -grid_scale * b + (j + 0.5) * dy
        wx = (xi / l1 - spin * y / l3) * dx
        px = 0.0
        py = 0.0
        # march from the leading edge (x = +a) to the trailing edge (x = -a)
        for i in range(nx - 1, -1, -1):
            x = -grid_scale * a + (i + 0.5) * dx
            pn = pmax * (1.0 - (x / a) ** 2 - (y / b) ** 2)
            if pn <= 0.0:
                px = 0.0
                py = 0.0
                continue
            px -= wx
            py -= (eta / l2 + spin * x / l3) * dx
            bound = mu * pn
            pabs = math.sqrt(px * px + py * py)
            if pabs > bound:
                px *= bound / pabs
                py *= bound / pabs
            fx += px * da
            fy += py * da
            mz += (x * py - y * px) * da
    if independent_wheel:
        fx = 0.0
    return fx, fy, mz


@numba.njit(cache=True)
def _polach_nb(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
               k_a, k_s, friction_ratio, friction_decay, speed, independent_wheel):
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    return _polach_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b, shear_modulus,
                        mu, k_a, k_s, friction_ratio, friction_decay, speed, independent_wheel)


@numba.njit(cache=True)
def _polach_core(c11, c22, c23, c33, xi, eta, spin, normal_force, a, b, shear_modulus, mu,
                 k_a, k_s, friction_ratio, friction_decay, speed, independent_wheel):
    g = shear_modulus
    if independent_wheel:
        xi = 0.0
    # spin-corrected lateral creepage and total creepage (Polach 2000, eq. 14-15)
    syc = eta + spin * a
    if abs(syc) <= abs(eta):
        syc = eta
    sc = math.sqrt(xi * xi + syc * syc)
    s = math.sqrt(xi * xi + eta * eta)
    # falling friction, Polach 2005 eq. (17): mu = mu0 ((1 - A) exp(-B w) + A), w = V s_C
    if friction_ratio < 1.0:
        mu_eff = mu * ((1.0 - friction_ratio) * math.exp(-friction_decay * speed * sc) + friction_ratio)
    else:
        mu_eff = mu
    qmu = normal_force * mu_eff
    x = 0.0
    t = 0.0
    if s > 0.0:
        # gradient of tangential stress in the adhesion area, eps (Polach 2000 eq. 5, 12)
        cmix = math.sqrt((c11 * xi) ** 2 + (c22 * eta) ** 2) / s
        eps = 0.25 * g * math.pi * a * b * cmix * sc / qmu
        f = 2.0 * qmu / math.pi * (k_a * eps / (1.0 + (k_a * eps) ** 2) + math.atan(k_s * eps))
        x = -f * xi / sc
        t = -f * eta / sc
    if spin != 0.0 and sc > 0.0:
        # lateral force from spin (Polach 2000 eq. 16-19)
        kfac = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
        eps_m = 8.0 / 3.0 * g * b * math.sqrt(a * b) / qmu * c23 * sc / kfac
        d = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0)
        km = abs(eps_m) * (d ** 3 / 3.0 - d * d / 2.0 + 1.0 / 6.0) - math.sqrt((1.0 - d * d) ** 3) / 3.0
        t += 9.0 / 16.0 * a * qmu * km * kfac * spin / sc
    ab = a * b
    sab = math.sqrt(ab)
    m = g * ab * sab * (c23 * eta - sab * c33 * spin)
    return x, t, m


# ---------------------------------------------------------------------------------------------
# input checks





# Ranges of a wheel-rail contact (the laws are fitted and validated there): semi-axes of a few
# mm to a few cm, ellipse ratio a/b of Kalker's table (0.1..10) and its asymptotes beyond, up to
# ×5; creepages up to a wheelspin; friction up to the train file's bound (nonlinear.friction).
MAX_SEMI_AXIS = 0.05           # m
SEMI_AXIS_RATIO = (0.02, 50.0)  # a/b [-]
MAX_CREEPAGE = 10.0            # |xi|, |eta| [-]: -1 is a locked wheel, > 1 a wheelspin
MAX_SPIN = 100.0               # |spin| [1/m]: sin(γ)/r0 of a flange contact is ~2 1/m
MAX_NORMAL_FORCE = 5.0e6       # N, ~50 times a static wheel load
MAX_FRICTION = 1.5             # -, as nonlinear.friction of the train schema


def _common(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu):
    nu_v = check_number("nu", nu)
    if not 0.0 <= nu_v <= 0.5:
        raise InputError("nu", f"Poisson's ratio must lie in [0, 0.5], got {nu!r}")
    n = check_number("normal_force", normal_force, "N", minimum=0.0, maximum=MAX_NORMAL_FORCE)
    a_v = check_number("a", a, "m", minimum=0.0, maximum=MAX_SEMI_AXIS)
    b_v = check_number("b", b, "m", minimum=0.0, maximum=MAX_SEMI_AXIS)
    if a_v > 0.0 and b_v > 0.0 and not SEMI_AXIS_RATIO[0] <= a_v / b_v <= SEMI_AXIS_RATIO[1]:
        raise InputError("a", f"semi-axis ratio a/b = {a_v / b_v:.4g} (a = {a_v:g} m, "
                         f"b = {b_v:g} m); expected {SEMI_AXIS_RATIO[0]:g} <= a/b <= "
                         f"{SEMI_AXIS_RATIO[1]:g} (Kalker's table covers 0.1..10)")
    if n > 0.0:
        # a loaded contact has a finite ellipse: a = 0 or b = 0 would silently give zero forces
        for name, val in (("a", a_v), ("b", b_v)):
            if not val > 0.0:
                raise InputError(name, f"contact semi-axis {name} = {val!r} m: must be > 0 m when "
                                 f"the normal force N = {n:g} N is > 0 (a = b = 0 only with N = 0, "
                                 f"lift-off)")
    return (check_number("xi", xi, minimum=-MAX_CREEPAGE, maximum=MAX_CREEPAGE),
            check_number("eta", eta, minimum=-MAX_CREEPAGE, maximum=MAX_CREEPAGE),
            check_number("spin", spin, "1/m", minimum=-MAX_SPIN, maximum=MAX_SPIN),
            n, a_v, b_v,
            check_number("shear_modulus", shear_modulus, "Pa", minimum=0.0, strict=True),
            nu_v, check_number("mu", mu, minimum=0.0, maximum=MAX_FRICTION, strict=True))


def _result(values):
    return tuple(float(v) for v in values)


# ---------------------------------------------------------------------------------------------
# public laws


def kalker_linear(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu=math.inf,
                  correction=1.0, independent_wheel=False):
    """Kalker's linear theory (thesis §3.3.3.1; Kalker 1967, 1990).

    X = -f11 ξx, T = -f22 ξy - f23 ξsp, M = f23 ξy - f33 ξsp with
    f11 = k G a b C11, f22 = k G a b C22, f23 = k G (ab)^{3/2} C23, f33 = k G (ab)^2 C33
    (:func:`raildyn.contact.kalker.creep_coefficients`). No saturation: μ is accepted for the
    common signature and ignored (infinite-friction theory).

    Parameters
    ----------
    xi, eta : float
        Longitudinal, lateral creepage [-].
    spin : float
        Spin creepage [1/m].
    normal_force : float
        N [N].
    a, b : float
        Contact semi-axes, rolling / lateral direction [m].
    shear_modulus : float
        G [Pa].
    nu : float
        Poisson's ratio [-].
    mu : float, optional
        Friction coefficient [-], unused.
    correction : float, optional
        Factor k on the coefficients [-] (1.0; 0.7 usual, thesis §5.4.3).
    independent_wheel : bool, optional
        If True, f11 = 0 (X = 0).

    Returns
    -------
    X [N], T [N], M [N·m] : float
    """
    args = _common(xi, eta, spin, normal_force, a, b, shear_modulus, nu, 1.0 if math.isinf(mu) else mu)
    k = check_number("correction", correction, minimum=0.0, strict=True)
    return _result(_kalker_linear_nb(*args, k, bool(independent_wheel)))


def johnson_vermeulen(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                      correction=1.0, independent_wheel=False):
    """Johnson–Vermeulen law without spin (thesis §3.3.3.2; Vermeulen & Johnson 1964).

    β = 3μN/(πabG), e = (C11 ξx, C22 ξy), γ = 1 - |e|/(πβ),
    F = μN(1 - γ³) for 0 <= γ <= 1, F = μN for γ < 0, (X, T) = -F e/|e|.
    Small creepages give X = -f11 ξx, T = -f22 ξy (Kalker linear). Spin does not enter X, T;
    M is Kalker's linear spin moment f23 ξy - f33 ξsp.

    Parameters and returns as :func:`kalker_linear`; ``mu`` [-] is required (> 0); the
    correction factor k multiplies the C_ij.
    """
    args = _common(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu)
    k = check_number("correction", correction, minimum=0.0, strict=True)
    return _result(_johnson_vermeulen_nb(*args, k, bool(independent_wheel)))


def shen_hedrick_elkins(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                        correction=1.0, independent_wheel=False):
    """Johnson–Vermeulen with the Shen–Hedrick–Elkins spin term (thesis §3.3.3.2; Shen,
    Hedrick & Elkins 1983) — the law of the thesis's nonlinear model (§5.4.3).

    e = (C11 ξx, C22 ξy + sqrt(ab) C23 ξsp), u = |e| a b G / (3 μ N) (= 1 - γ),
    F = μN (1 - (1 - u)³) for u < 1 (= μN (u - u²/3 + u³/27) in SHE's variable 3u), F = μN beyond,
    (X, T) = -F e/|e|; M = G (ab)^{3/2} (C23 ξy - sqrt(ab) C33 ξsp) (Kalker linear, not saturated,
    as the thesis states). Small creepages give Kalker's linear X, T, M.

    Parameters and returns as :func:`kalker_linear`; ``mu`` [-] is required (> 0); the
    correction factor k multiplies the C_ij (0.7 in the thesis's simulations).
    """
    args = _common(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu)
    k = check_number("correction", correction, minimum=0.0, strict=True)
    return _result(_shen_hedrick_elkins_nb(*args, k, bool(independent_wheel)))


def shen_hedrick_elkins_no_spin_moment(xi, eta, spin, normal_force, a, b, shear_modulus, nu,
                                       mu, correction=1.0, independent_wheel=False):
    """:func:`shen_hedrick_elkins` without the spin moment: (X, T) the same, M = 0 — DYTSI's
    creep forces (its ``CooperriderOrthogonalModel``: F̃x = −a b G C11 ξx,
    F̃y = −a b G (C22 ξy + √(ab) C23 ξs), saturated by Shen–Hedrick–Elkins' scaling of
    Johnson–Vermeulen's cubic, no spin moment; docs/findings.md, "Cooperrider car on DYTSI's
    table"), for like-with-like comparisons with it.

    Parameters and returns as :func:`kalker_linear` (M = 0 N·m).
    """
    args = _common(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu)
    k = check_number("correction", correction, minimum=0.0, strict=True)
    return _result(_she_no_spin_moment_nb(*args, k, bool(independent_wheel)))


def fastsim(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
            nx=48, ny=44, grid_scale=1.1, independent_wheel=False):
    """Kalker's simplified theory, algorithm FASTSIM (Kalker 1982), parabolic traction bound.

    Flexibilities L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G), L3 = π a sqrt(a/b)/(4 C23 G); pressure
    p = 2N/(πab)(1 - x²/a² - y²/b²). The potential contact area
    [-s a, s a] × [-s b, s b] (s = ``grid_scale``) is divided into nx × ny rectangular elements;
    elements whose centre has p > 0 are in contact. Each row (strip) is marched from the leading
    edge x = +a with the implicit Euler step of CONTACT's FASTSIM
    p_i = p_{i-1} - dx (ξx/L1 - ξsp y/L3, ξy/L2 + ξsp x_i/L3), then |p_i| <= μ p(x_i, y) is enforced
    by scaling. X, T = Σ p dA, M = Σ (x p_y - y p_x) dA.

    The defaults nx = 48, ny = 44, s = 1.1 are the grid of CONTACT's ``tractcurv`` example and
    reproduce its FASTSIM results (series 3 of the reference data). The marching scheme is first
    order in dx: in the linear regime it overestimates Kalker's simplified-theory slope by about
    dx/(2a) relative (≈ 3 % on the default grid); refine nx, ny for the converged result.

    Parameters
    ----------
    xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu
        As :func:`kalker_linear`; ``mu`` [-] required.
    nx, ny : int, optional
        Number of elements in the rolling and lateral directions (>= 2).
    grid_scale : float, optional
        Size of the potential contact area relative to the ellipse's bounding box (>= 1).
    independent_wheel : bool, optional
        ξx ignored and X = 0.

    Returns
    -------
    X [N], T [N], M [N·m] : float
    """
    args = _common(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu)
    for name, n in (("nx", nx), ("ny", ny)):
        if isinstance(n, bool) or int(n) != n or int(n) < 2:
            raise InputError(name, f"must be an integer >= 2, got {n!r}")
    s = check_number("grid_scale", grid_scale)
    if s < 1.0:
        raise InputError("grid_scale", f"must be >= 1 (the grid must cover the ellipse), got {grid_scale!r}")
    return _result(_fastsim_nb(*args, int(nx), int(ny), s, bool(independent_wheel)))


def polach(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
           k_a=1.0, k_s=1.0, friction_ratio=1.0, friction_decay=0.0, speed=None,
           independent_wheel=False):
    """Polach's creep-force law with falling friction and reduction factors (Polach 2000, 2005).

    F = 2Qμ/π [k_A ε/(1 + (k_A ε)²) + arctan(k_S ε)], ε = (1/4) G π a b C s_C/(Q μ)
    with C = sqrt((C11 ξx)² + (C22 ξy)²)/s, s = sqrt(ξx² + ξy²), s_C = sqrt(ξx² + ξyC²),
    ξyC = ξy + ξsp a if |ξy + ξsp a| > |ξy| else ξy; X = -F ξx/s_C, T = -F ξy/s_C + T_S with the
    spin term T_S = (9/16) a Q μ K_M (1 + 6.3(1 - e^{-a/b})) ξsp/s_C,
    K_M = |ε_M|(δ³/3 - δ²/2 + 1/6) - (1 - δ²)^{3/2}/3, δ = (ε_M² - 1)/(ε_M² + 1),
    ε_M = (8/3) G b sqrt(ab) C23 s_C / (Q μ (1 + 6.3(1 - e^{-a/b}))).
    Friction falls with the slip velocity w = V s_C: μ = μ0 ((1 - A) e^{-B w} + A) (Polach 2005).
    k_A = k_S = 1 and A = 1 give Polach 2000 (small creepages: Kalker's linear X and T).
    M is Kalker's linear spin moment (Polach gives none).

    Parameters
    ----------
    xi, eta, spin, normal_force, a, b, shear_modulus, nu
        As :func:`kalker_linear`.
    mu : float
        Maximum (static) friction coefficient μ0 [-].
    k_a, k_s : float, optional
        Reduction factors of the initial slope in the adhesion and slip areas [-],
        0 < k_S <= k_A <= 1 (Polach 2005).
    friction_ratio : float, optional
        A = μ∞/μ0 [-], 0 < A <= 1 (1: constant friction).
    friction_decay : float, optional
        B [s/m], >= 0.
    speed : float, optional
        Vehicle speed V [m/s]; required when A < 1.
    independent_wheel : bool, optional
        ξx ignored and X = 0.

    Returns
    -------
    X [N], T [N], M [N·m] : float
    """
    args = _common(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu)
    ka = check_number("k_a", k_a, minimum=0.0, strict=True)
    ks = check_number("k_s", k_s, minimum=0.0, strict=True)
    if ka > 1.0 or ks > ka:
        raise InputError("k_s", f"reduction factors must satisfy 0 < k_s <= k_a <= 1, got k_a={k_a!r}, k_s={k_s!r}")
    ratio = check_number("friction_ratio", friction_ratio, minimum=0.0, strict=True)
    if ratio > 1.0:
        raise InputError("friction_ratio", f"A = mu_inf/mu_0 must lie in (0, 1], got {friction_ratio!r}")
    decay = check_number("friction_decay", friction_decay, minimum=0.0)
    if ratio < 1.0 and speed is None:
        raise InputError("speed", "the vehicle speed [m/s] is required with falling friction (friction_ratio < 1)")
    v = 0.0 if speed is None else check_number("speed", speed, minimum=0.0)
    return _result(_polach_nb(*args, ka, ks, ratio, decay, v, bool(independent_wheel)))


kalker_linear.compiled = _kalker_linear_nb
johnson_vermeulen.compiled = _johnson_vermeulen_nb
shen_hedrick_elkins.compiled = _shen_hedrick_elkins_nb
shen_hedrick_elkins_no_spin_moment.compiled = _she_no_spin_moment_nb
fastsim.compiled = _fastsim_nb
polach.compiled = _polach_nb

# Public names of the compiled kernels (numba njit functions with the positional arguments
# of the laws above, returning (X, T, M)), for other compiled code such as the simulation
# kernels; the underscore names stay as aliases.
kalker_linear_kernel = _kalker_linear_nb
johnson_vermeulen_kernel = _johnson_vermeulen_nb
shen_hedrick_elkins_kernel = _shen_hedrick_elkins_nb
fastsim_kernel = _fastsim_nb
polach_kernel = _polach_nb
__all__ += ["kalker_linear_kernel", "johnson_vermeulen_kernel", "shen_hedrick_elkins_kernel",
            "fastsim_kernel", "polach_kernel"]

#: Creep laws a compiled kernel can call by number (numba dispatches on an int, not a name).
LAW_IDS = {"none": 0, "kalker-linear": 1, "johnson-vermeulen": 2, "shen-hedrick-elkins": 3,
           "fastsim": 4, "polach": 5, "shen-hedrick-elkins-no-spin-moment": 6}


@numba.njit(cache=True)
def creep_forces_by_id(law, xi, eta, spin, n, a, b, g, nu, mu, corr, indep):
    """(X, T, M) of the law numbered ``law`` (:data:`LAW_IDS`) from compiled code.

    Kalker-linear, Johnson–Vermeulen and Shen–Hedrick–Elkins (with or without its spin moment)
    take the correction factor
    ``corr`` on their coefficients; FASTSIM (48 × 44 grid, scale 1.1) and Polach (k_A = k_S = 1,
    no falling friction) run with their public defaults and ``corr`` scales their forces.
    Law 0 (or any other number) gives no creep force.
    """
    if law < 1 or law > 6 or n <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    return creep_forces_by_id_with_coefficients(law, c11, c22, c23, c33, xi, eta, spin, n, a,
                                                b, g, mu, corr, indep)


@numba.njit(cache=True)
def creep_forces_by_id_with_coefficients(law, c11, c22, c23, c33, xi, eta, spin, n, a, b, g,
                                         mu, corr, indep):
    """:func:`creep_forces_by_id` with Kalker's coefficients C11 … C33 of the ellipse
    (:func:`raildyn.contact.kalker.kalker_coefficients`, at a/b) given: they depend on a/b
    only, so that a caller evaluating one contact at several normal forces (a, b ∝ N^(1/3),
    a/b fixed) looks them up once."""
    if n <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    if law == 1:
        return _kalker_linear_core(c11, c22, c23, c33, xi, eta, spin, n, a, b, g, corr, indep)
    if law == 2 or law == 3:
        return _saturated_core(c11, c22, c23, c33, xi, eta, spin, n, a, b, g, mu, corr, indep,
                               law == 3)
    if law == 6:
        x, t, _ = _saturated_core(c11, c22, c23, c33, xi, eta, spin, n, a, b, g, mu, corr,
                                  indep, True)
        return x, t, 0.0
    if law == 4:
        x, t, m = _fastsim_core(c11, c22, c23, xi, eta, spin, n, a, b, g, mu, 48, 44, 1.1,
                                indep)
        return corr * x, corr * t, corr * m
    if law == 5:
        x, t, m = _polach_core(c11, c22, c23, c33, xi, eta, spin, n, a, b, g, mu, 1.0, 1.0, 1.0,
                               0.0, 1.0, indep)
        return corr * x, corr * t, corr * m
    return 0.0, 0.0, 0.0


#: The Johnson–Vermeulen saturation of a linear (X, T) pair, for compiled code that forms its
#: own linear forces (e.g. with Joly's fixed coefficients).
saturate_johnson_vermeulen = _saturate_jv

__all__ += ["LAW_IDS", "creep_forces_by_id", "creep_forces_by_id_with_coefficients",
            "saturate_johnson_vermeulen"]

#: Creep laws by name.
CREEP_LAWS: dict[str, Callable] = {
    "kalker-linear": kalker_linear,
    "johnson-vermeulen": johnson_vermeulen,
    "shen-hedrick-elkins": shen_hedrick_elkins,
    "shen-hedrick-elkins-no-spin-moment": shen_hedrick_elkins_no_spin_moment,
    "fastsim": fastsim,
    "polach": polach,
}


def get_creep_law(law: str | Callable) -> Callable:
    """Return a creep law from its name (``CREEP_LAWS``; ``_`` is read as ``-``) or a callable.

    Raises
    ------
    InputError
        For an unknown name (the message lists the known ones) or a non-callable object.
    """
    if callable(law):
        return law
    if isinstance(law, str):
        key = law.strip().lower().replace("_", "-")
        if key in CREEP_LAWS:
            return CREEP_LAWS[key]
        raise InputError("creep_law", f"unknown creep law {law!r}; known: {', '.join(CREEP_LAWS)}")
    raise InputError("creep_law", f"must be a law name or a callable, got {law!r}")


def creep_forces(law: str | Callable, xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu,
                 **parameters) -> tuple[float, float, float]:
    """Evaluate a creep law chosen by name or given as a callable.

    Parameters
    ----------
    law : str or callable
        A name of :data:`CREEP_LAWS` or a law with the common signature.
    xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu
        As :func:`kalker_linear` (units: -, -, 1/m, N, m, m, Pa, -, -).
    **parameters
        Law-specific keyword parameters (e.g. ``nx`` for FASTSIM, ``k_a`` for Polach).

    Returns
    -------
    X [N], T [N], M [N·m] : float
    """
    fn = get_creep_law(law)
    try:
        return fn(xi, eta, spin, normal_force, a, b, shear_modulus, nu, mu, **parameters)
    except TypeError as exc:
        if parameters:
            raise InputError("parameters", f"{sorted(parameters)} not accepted by creep law {law!r}: {exc}") from None
        raise


__all__.append("creep_forces")
