"""The wheel–rail forces of a contact body — a solid wheelset or a running gear's pair of
independent wheels — written once for both nonlinear kernels (:mod:`raildyn.simulation.nonlinear`,
the Talgo set's; :mod:`raildyn.simulation.topology_kernel`, every vehicle's).

A body's two wheels share a work row ``wk`` (float64, at least 32): per wheel ``o = 12 wi``
(wi 0 left, 1 right) its contact angle γ [rad], rolling radius r [m], lateral position of the
contact point e [m], cos γs, sin γs (γs = ±γ), y_c = ±e, the creepages ξx, ξy [1] and ξsp
[1/m], the Hertz semi-axes a, b [m] at a normal force of 1 N; Kalker's C11, C22, C23, C33 [1]
at ``24 + 4 wi``.

* :func:`wheel_contact_state` fills a wheel's part of the row from the body's motion and the
  wheel's geometry (tabulated contact: the table's γ, r, e and curvatures; Joly's analytic
  contact, thesis eq. 3.4: the linearised γ, r, e).
* :func:`wheel_creep` gives a wheel's creep forces X, T, M [N, N, N·m] and its Hertz semi-axes
  at a normal force N [N] (a, b ∝ N^(1/3); a law of :mod:`raildyn.contact.creep` by number, or
  Kalker's linear forces with constant coefficients on Joly's contact, optionally saturated).
* :func:`normal_forces` solves the body's vertical and roll balance of the wheel forces
  N n + T t (the multipliers of the eliminated w, θ, thesis eq. 5.19) for (N_L, N_R), with T
  from the creep law.
"""

from __future__ import annotations

import math

import numba

from ..contact.creep import creep_forces_by_id_with_coefficients, saturate_johnson_vermeulen
from ..contact.creepage import contact_creepages_nb
from ..contact.hertz import hertz_contact_nb
from ..contact.kalker import kalker_coefficients_nb

__all__ = ["contact_generalised_forces", "normal_forces", "wheel_contact_state", "wheel_creep"]


@numba.njit(cache=True, inline="always")
def wheel_contact_state(wk, wi, mode, creep_law, V, ud, wd, u, psi, yaw_rate, thd, th, gam, rr,
                        ee, cx, cy, spin_radius, solid, estar, poisson, r0, e0, gamma0,
                        gamma_slope, conicity):
    """Fill wheel ``wi``'s part of the work row ``wk`` (module docstring).

    Parameters
    ----------
    mode : int
        0 tabulated contact (``gam``, ``rr``, ``ee`` [rad, m, m] and the principal curvatures
        ``cx``, ``cy`` [1/m] of the wheel's table row), 1 Joly's contact (γ = γ0 ± γ′u,
        r = r0 ± λu, e = e0; the table arguments are not read).
    creep_law : int
        The creep law's number (0: none; Kalker's coefficients are only needed by the others).
    V : float
        Running speed [m/s].
    ud, wd : float
        The body's lateral velocity and the wheel's vertical velocity relative to its rail
        [m/s].
    u, psi, yaw_rate, thd, th : float
        Lateral position relative to the wheel's rail [m], yaw [rad], absolute yaw rate
        (ψ̇ + V κ) [rad/s], roll rate [rad/s], roll [rad].
    spin_radius : float
        Rolling radius of the centred wheelset [m]: a solid axle spins both wheels at
        V / spin_radius, an independent wheel at V / r of its own contact.
    solid : int
        1 solid axle, 0 independent wheels (ξx = 0).
    estar, poisson : float
        Combined modulus E* [Pa] and Poisson's ratio of the Hertz contact.
    r0, e0, gamma0, gamma_slope, conicity : float
        Joly's contact: nominal rolling radius [m], half contact spacing [m], γ0 [rad],
        dγ/du [rad/m], conicity λ [1].
    """
    side = 1.0 if wi == 0 else -1.0
    o = 12 * wi
    if mode == 0:
        omega = V / spin_radius if solid == 1 else V / rr
        xi, eta, sp = contact_creepages_nb(V, ud, psi, yaw_rate, thd, gam, rr, ee, side, omega,
                                           wd, th)
        if solid == 0:
            xi = 0.0
        ha1, hb1, _, _ = hertz_contact_nb(1.0, 0.5 * cx, 0.5 * cy, estar)
        wk[o + 9] = ha1
        wk[o + 10] = hb1
        # Kalker's coefficients depend on a/b only, the same at every normal force of the
        # Newton iteration (a, b ∝ N^(1/3)): looked up once per wheel
        if creep_law != 0:
            oc = 24 + 4 * wi
            wk[oc], wk[oc + 1], wk[oc + 2], wk[oc + 3] = kalker_coefficients_nb(ha1 / hb1,
                                                                                poisson)
    else:
        gam = gamma0 + side * gamma_slope * u
        rr = r0 + side * conicity * u
        ee = e0
        eta = (ud + r0 * thd) / V - psi
        sp = yaw_rate / V - side * gam / r0
        xi = -side * (conicity * u / r0 + e0 * yaw_rate / V)
    gs = side * gam
    wk[o + 0] = gam
    wk[o + 1] = rr
    wk[o + 2] = ee
    wk[o + 3] = math.cos(gs)
    wk[o + 4] = math.sin(gs)
    wk[o + 5] = side * ee
    wk[o + 6] = xi
    wk[o + 7] = eta
    wk[o + 8] = sp


@numba.njit(cache=True)
def wheel_creep(N, wk, o, mode, law, shear, mu, corr, f11, f22, f23, f33, solid, jsat):
    """Creep forces (X, T, M) [N, N, N·m] and Hertz semi-axes (a, b) [m] of one wheel at
    normal force N [N]: ``wk[o:o + 12]`` the wheel's geometry and creepages,
    ``wk[24 + 4 o / 12:][:4]`` Kalker's C11 … C33 (module docstring).

    ``mode`` 0: law number ``law`` of :mod:`raildyn.contact.creep` (shear modulus ``shear``
    [Pa], friction coefficient ``mu``, its reduction ``corr``) on the Hertz ellipse, a, b ∝
    N^(1/3). ``mode`` 1 (Joly's contact, the linear model's): Kalker's linear forces with the
    constant coefficients f11, f22, f23 [N], f33 [N·m²], independent of N, or, with ``jsat`` 1
    and law 2 or 3, saturated (:func:`_joly_saturated`). ``law`` 0: no creep forces.
    ``solid`` 0: independent wheels (X = 0).
    """
    xi = wk[o + 6]
    eta = wk[o + 7]
    sp = wk[o + 8]
    if mode == 0:
        c = N ** (1.0 / 3.0) if N > 0.0 else 0.0
        ha = wk[o + 9] * c
        hb = wk[o + 10] * c
        oc = 24 + (o // 12) * 4
        X, T, M = creep_forces_by_id_with_coefficients(law, wk[oc], wk[oc + 1], wk[oc + 2],
                                                       wk[oc + 3], xi, eta, sp, N, ha, hb,
                                                       shear, mu, corr, solid == 0)
        return X, T, M, ha, hb
    on = 1.0 if law != 0 else 0.0
    if jsat == 1 and (law == 2 or law == 3):
        return _joly_saturated(law, xi, eta, sp, N, f11, f22, f23, f33, mu, solid)
    X = -on * f11 * xi if solid == 1 else 0.0
    T = on * (-f22 * eta - f23 * sp)
    M = on * (f23 * eta - f33 * sp)
    return X, T, M, 0.0, 0.0


@numba.njit(cache=True)
def _joly_saturated(law, xi, eta, sp, N, f11, f22, f23, f33, mu, solid):
    """Joly contact with the linear Kalker forces saturated at μN by the Johnson–Vermeulen
    curve |F| = μN (1 − (1 − β)³), β = |F_lin| / (3 μN) (:func:`raildyn.contact.creep.
    saturate_johnson_vermeulen` with a b G = 1, so that the creepage-force product is the
    linear force itself): law 2 (Johnson–Vermeulen) saturates the longitudinal and the
    lateral creepage forces and adds the spin's f23 term unsaturated, law 3
    (Shen–Hedrick–Elkins) saturates the lateral force with its spin term. No force without
    contact (N ≤ 0)."""
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    ex = f11 * xi if solid == 1 else 0.0
    ty = f22 * eta + f23 * sp if law == 3 else f22 * eta
    sx, sy = saturate_johnson_vermeulen(ex, ty, N, 1.0, 1.0, 1.0, mu)
    if law == 2:
        sy -= f23 * sp
    return sx, sy, f23 * eta - f33 * sp, 0.0, 0.0


@numba.njit(cache=True, inline="always")
def _independent_of_n(mode, law, jsat):
    """Whether creep law ``law`` gives forces independent of the normal force: Joly's contact
    unsaturated (``mode`` 1), or no creep law."""
    return (mode == 1 and not (jsat == 1 and (law == 2 or law == 3))) or law == 0


@numba.njit(cache=True, inline="always")
def normal_forces(wk, Rw, Rt, warm, NL, NR, dTL, dTR, mode, law_left, law_right, shear, mu,
                  corr, f11, f22, f23, f33, solid, jsat):
    """The normal forces (N_L, N_R) [N] of a contact body and its wheels' forces at them.

    The vertical and roll balance of the wheel forces N n + T t (thesis eq. 5.19):

        Σ N_i cos γs_i + T_i sin γs_i = Rw,   Σ N_i m_i + T_i l_i = Rt,

    m_i = y_c cos γs − r sin γs, l_i = y_c sin γs + r cos γs, with ``Rw`` [N] and ``Rt``
    [N·m] the body's vertical and roll rows of the eliminated w, θ, and T_i = T_i(N_i) from
    the creep law (saturation μN, Hertz a, b ∝ N^(1/3)), solved by Newton's method on
    (N_L, N_R) — a fixed-point iteration does not converge in flange contact, where T sin γ is
    as large as N cos γ. The start is the warm one (``warm``: ``NL``, ``NR`` with the slopes
    dT/dN ``dTL``, ``dTR`` of consecutive calls, so that no extra creep-law call is needed
    when it has already converged) or the balance without creep forces with forward-difference
    slopes; then secants. It stops when the correction is below 1e-14 of the load — a few
    hundred times the rounding of the residual, and far below the normal-force changes of the
    Jacobian's difference steps (1.5e-8 of a state), which the forces must resolve — and
    returns the forces evaluated at that iterate. When T does not depend on N on either wheel
    (Joly's contact unsaturated, or no creep law) one exact step is taken. ``wk`` holds both
    wheels' rows (:func:`wheel_contact_state`); ``law_left``, ``law_right`` are each wheel's
    creep law number and the other law arguments :func:`wheel_creep`'s.

    Returns
    -------
    (N_L, N_R, dT_L/dN, dT_R/dN, X_L, T_L, M_L, a_L, b_L, X_R, T_R, M_R, a_R, b_R)
    """
    a11 = wk[3]
    a12 = wk[15]
    a21 = wk[5] * wk[3] - wk[1] * wk[4]
    a22 = wk[17] * wk[15] - wk[13] * wk[16]
    l1 = wk[5] * wk[4] + wk[1] * wk[3]
    l2 = wk[17] * wk[16] + wk[13] * wk[15]
    det = a11 * a22 - a12 * a21
    have_slope = warm
    if not warm:
        NL = (Rw * a22 - a12 * Rt) / det
        NR = (a11 * Rt - a21 * Rw) / det
        dTL = 0.0
        dTR = 0.0
    scale = abs(Rw) + 1.0
    hL = 1e-7 * scale
    NLo = 0.0
    NRo = 0.0
    TLo = 0.0
    TRo = 0.0
    settled = False
    XL = TL = ML = haL = hbL = 0.0
    XR = TR = MR = haR = hbR = 0.0
    linear = _independent_of_n(mode, law_left, jsat) and _independent_of_n(mode, law_right, jsat)
    for it in range(30):
        XL, TL, ML, haL, hbL = wheel_creep(NL, wk, 0, mode, law_left, shear, mu, corr, f11,
                                           f22, f23, f33, solid, jsat)
        XR, TR, MR, haR, hbR = wheel_creep(NR, wk, 12, mode, law_right, shear, mu, corr, f11,
                                           f22, f23, f33, solid, jsat)
        f1 = a11 * NL + a12 * NR + wk[4] * TL + wk[16] * TR - Rw
        f2 = a21 * NL + a22 * NR + l1 * TL + l2 * TR - Rt
        if linear:
            # T does not depend on N: one exact step, then the forces (and, with the Hertz
            # contact, the semi-axes) at the solution
            if it == 1:
                settled = True
                break
            NL -= (f1 * a22 - a12 * f2) / det
            NR -= (a11 * f2 - a21 * f1) / det
            continue
        # dT/dN: the warm start's slope, or a forward difference; then the secant through the
        # last two iterates when they are far enough apart to be accurate (else the last
        # slope: the correction is then already tiny)
        if not have_slope:
            dTL = 0.0
            if NL + hL > 0.0:
                dTL = (wheel_creep(NL + hL, wk, 0, mode, law_left, shear, mu, corr, f11, f22,
                                   f23, f33, solid, jsat)[1] - TL) / hL
            dTR = 0.0
            if NR + hL > 0.0:
                dTR = (wheel_creep(NR + hL, wk, 12, mode, law_right, shear, mu, corr, f11, f22,
                                   f23, f33, solid, jsat)[1] - TR) / hL
            have_slope = True
        elif it > 0:
            if abs(NL - NLo) > hL:
                dTL = (TL - TLo) / (NL - NLo)
            if abs(NR - NRo) > hL:
                dTR = (TR - TRo) / (NR - NRo)
        j11 = a11 + wk[4] * dTL
        j12 = a12 + wk[16] * dTR
        j21 = a21 + l1 * dTL
        j22 = a22 + l2 * dTR
        dj = j11 * j22 - j12 * j21
        dNL = (f1 * j22 - j12 * f2) / dj
        dNR = (j11 * f2 - j21 * f1) / dj
        if abs(dNL) + abs(dNR) < 1e-14 * scale:
            settled = True
            break
        NLo, NRo, TLo, TRo = NL, NR, TL, TR
        NL -= dNL
        NR -= dNR
    if not settled:
        # iteration cap reached (not seen in practice): forces at the last iterate, so that
        # N, the forces and the semi-axes stay consistent
        XL, TL, ML, haL, hbL = wheel_creep(NL, wk, 0, mode, law_left, shear, mu, corr, f11,
                                           f22, f23, f33, solid, jsat)
        XR, TR, MR, haR, hbR = wheel_creep(NR, wk, 12, mode, law_right, shear, mu, corr, f11,
                                           f22, f23, f33, solid, jsat)
    return NL, NR, dTL, dTR, XL, TL, ML, haL, hbL, XR, TR, MR, haR, hbR


@numba.njit(cache=True, inline="always")
def contact_generalised_forces(wk, mode, th1, w1, qu, qpsi, NL, NR, XL, TL, ML, haL, hbL, XR,
                               TR, MR, haR, hbR, want_diag, diag_w, row):
    """Add the wheels' creep forces to the contact body's generalised forces on its lateral
    position u and yaw ψ — their virtual work along the slip velocities, through the
    eliminated z, φ (Γw′ ``w1``, Γθ′ ``th1``) on tabulated contact — and, with ``want_diag``,
    write each wheel's row of ``diag_w[row]`` (:data:`raildyn.simulation.nonlinear.DIAG_WHEEL`:
    vertical and lateral wheel forces Q, Y [N], N [N], γ [rad], ξx, ξy, ξsp, X, T [N],
    M [N·m], a, b [m]).

    Returns (qu [N], qpsi [N·m], the number of wheels with N < 0).
    """
    nlift = 0
    for wi in range(2):
        side = 1.0 if wi == 0 else -1.0
        o = 12 * wi
        Xw = XL if wi == 0 else XR
        Tw = TL if wi == 0 else TR
        Mw = ML if wi == 0 else MR
        Nw = NL if wi == 0 else NR
        if Nw < 0.0:
            nlift += 1
        rr = wk[o + 1]
        cg = wk[o + 3]
        sg = wk[o + 4]
        yc = wk[o + 5]
        if mode == 0:
            qu += Tw * (cg * (1.0 + rr * th1) + sg * (w1 + yc * th1))
            qpsi += -yc * Xw + Mw * cg
        else:
            qu += Tw
            qpsi += -yc * Xw + Mw
        if want_diag != 0:
            Fy = -Nw * sg + Tw * cg
            diag_w[row, wi, 0] = Nw * cg + Tw * sg
            diag_w[row, wi, 1] = -side * Fy
            diag_w[row, wi, 2] = Nw
            diag_w[row, wi, 3] = wk[o]
            diag_w[row, wi, 4] = wk[o + 6]
            diag_w[row, wi, 5] = wk[o + 7]
            diag_w[row, wi, 6] = wk[o + 8]
            diag_w[row, wi, 7] = Xw
            diag_w[row, wi, 8] = Tw
            diag_w[row, wi, 9] = Mw
            diag_w[row, wi, 10] = haL if wi == 0 else haR
            diag_w[row, wi, 11] = hbL if wi == 0 else hbR
    return qu, qpsi, nlift
