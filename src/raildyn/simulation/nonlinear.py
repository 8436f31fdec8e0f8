"""Nonlinear model of the whole train on a track circuit: numba right-hand side (docs/design.md §6, §7.4).

It is the model of :func:`raildyn.model.assembly.assemble` — the same independent coordinates
q = [y_1..y_N, z_1..z_N, φ_1..φ_{N−1}, u_1..u_N], the same bodies, force elements and kinematic
maps (carbody yaw β_k = (y_{k+1} − y_k)/a_k, pitch, the guidance rows of the rodal yaw taken
from :func:`raildyn.model.assembly.guidance_rows`) — with other laws plugged in:

* **moving, rotating track frames** (§5.3.1): every coupling E_j has its frame (yaw αz_j, cant
  αx_j, from :func:`raildyn.track.kinematics.jit_frame_angles`); each body's coordinates are
  measured in the frame(s) of its couplings. The frames enter (i) as offsets of the element
  deflections — the rodal yaw offset ψ0_j (eq. 5.28–5.29), the relative yaw and roll of
  consecutive cars (αz_{j+1} − αz_{j−1})/2 and (αx_{j+1} − αx_{j−1})/2 (the chord form of
  Θ_j, eq. 5.30), the twist of a car over a transition (αx_k + αx_{k+1})/2 − αx_j at each of its
  air springs, the yaw of an end car against its restraint — and (ii) as inertial loads on the
  bodies: the specific force of the frame along its own axes, −a_nc along y
  (a_nc = V²κ cos αx + g sin αx, eq. 5.27) and V²κ sin αx − g cos αx along z (gravity on canted
  track, §5.4.3), and the torques −I_x α̈x, −I_z α̈z of the frame's angular acceleration
  (eq. 5.10). Products of the frame rate with the small relative velocities (Coriolis terms,
  of order Ω·u̇ ≈ 10⁻³ of the loads) are neglected, as are second-order (geometric) effects of
  gravity and spring preloads on the carbody roll — as in the linear model, so that the small
  amplitude limit on straight track is exactly the linear model (tested). With the model
  option ``[model] carbody_gravity_roll`` (the linear model's −m g h roll stiffness) the
  kernel applies the frame's specific force — gravity and, on canted track, its lateral and
  vertical components with the centripetal term — to each carbody's centre of mass at
  (−h sin φ, h cos φ) about the articulation line: the roll moment
  −m h (s_y cos φ + s_z sin φ), m g h sin φ on straight track (tested against the linear
  model with the option on).

  Deviations from the full rigid-body kinematics, allowed because they are small and
  stated: (a) Coriolis terms of the relative motion in the rotating frames, 2 Ω × ṙ with
  Ω = V κ: at V = 60 m/s on R = 1500 m Ω = 0.04 rad/s, so for a lateral velocity of
  0.05 m/s they are 2 Ω ṙ ≈ 4·10⁻³ m/s², under 0.5 % of a_nc = 1 m/s² (and of order
  10⁻³ of the loads); (b) the rodal's Γ′ ü terms in the normal forces inside the right-hand
  side (< 1 % of N, see below; the outputs include them); (c) without the option, the
  carbody's gravitational roll stiffness (as the thesis, §5.4.3); (d) the vertical drop
  h (1 − cos φ) of the carbody's centre of mass (second order in φ).
* **rigid contact constraint functions** w = Γw(u), θ = Γθ(u) from a tabulated contact geometry
  (:func:`raildyn.contact.geometry.compute_contact_table`, Akima splines, evaluated here with
  their first and second derivatives), or Joly's analytic geometry (eq. 3.4) for the cross-check
  with the linear model. The rodal's mass on u is m(1 + Γw′²) + I_x Γθ′², with its velocity term
  (m Γw′Γw″ + I_x Γθ′Γθ″) u̇² (Lagrange's equations of T = ½ m (u̇² + ẇ²) + ½ I_x θ̇² + …).
* **contact forces**: per wheel, creepages from the contact-point velocities
  (:func:`raildyn.contact.creepage.contact_creepages_nb`), Hertz ellipse from the current normal
  force and curvatures (:func:`raildyn.contact.hertz.hertz_contact_nb`), creep forces from a law
  of :mod:`raildyn.contact.creep` (Shen–Hedrick–Elkins by default), independent wheels (X = 0).
  The generalised forces are the virtual work of X, T, M along the slip velocities. The normal
  forces are workless in the reduced equations; they are recovered from the vertical and roll
  rows of the eliminated coordinates w, θ (the multipliers of eq. 5.19): two equations per
  rodal, nonlinear through the creep forces (which depend on N), solved by Newton's method
  (the wheel–rail forces of :mod:`raildyn.simulation.wheel_rail`, which the topology kernel
  calls too). A solid axle spins both wheels at V/r_c (r_c the rolling radius of the centred
  wheelset), independent wheels at V/r_i; the spin creepage uses the rodal roll θ
  (track-frame spin −Ω sin(γs − θ), :func:`~raildyn.contact.creepage.contact_creepages_nb`).
  The table is evaluated by :func:`raildyn.contact.geometry.evaluate_ppoly_uniform_into`, with
  Γw′ and Γθ′ appended as extra cubics for Γ″ (:func:`raildyn.simulation.system.kernel_table`).
  In the right-hand side the
  rodal's vertical/roll inertia uses the Γ″ u̇² terms only (Γ′ ü is not yet known there: < 1 %
  of N); the recorded outputs use the full acceleration.
* **track irregularities** (optional, :mod:`raildyn.simulation.excitation`): every running
  gear reads the positions of its two rails y_L, y_R, z_L, z_R, with their rates V d/ds and
  accelerations V² d²/ds², at its own distance s_j = s0_j + V t (so that consecutive running
  gears see them delayed by their spacing / V), from C² cubic splines evaluated by the
  contact table's evaluator. Each wheel's side of the rigid contact table is read at its
  displacement relative to its own rail (u − y_L, u − y_R: alignment moves both, gauge
  variation moves them apart), the rails' heights lift and roll the running gear
  (:func:`_rail_constraint`: w, θ follow the rails, with their velocity and acceleration
  terms in the u equation and in the normal-force rows), and the rails' vertical rates
  enter the creepages (:func:`_forces`, the wheel loop, says why the lateral rate does not:
  it is cancelled by the rail's yaw). Without irregularities (or all zero) the kernel takes
  exactly the code path it has without them.
* **suspension laws**: linear air springs (k_z, d_z) or the Nishimura model (one internal state
  per air spring, :mod:`raildyn.spec.train` ``NishimuraAirSpring``); inter-car yaw either
  rotational k_ψ, d_ψ or two rigid-front dampers at ±d (series stiffness k_s and the damper
  curve, one internal state per joint: the stroke σ of the +d damper,
  F = k_s (d Δβ − σ) = F_curve(σ̇), moment 2 d F).

Explicit constraints are eliminated (no index-3 DAE); the mass matrix is banded when the
coordinates are ordered by station, and is factorised each call by a banded Cholesky
decomposition (cost linear in the train length).
"""

from __future__ import annotations

import math

import numba

from ..contact.creep import LAW_IDS
from ..model.laws import damper_curve_velocity, nishimura_air_spring
from ..contact.geometry import evaluate_ppoly_uniform_into
from ..track.alignment import angles_by_distance_into
from .wheel_rail import contact_generalised_forces, normal_forces, wheel_contact_state

_ppoly_into = numba.njit(cache=True)(evaluate_ppoly_uniform_into)

__all__ = ["rhs_core", "record_core", "nishimura_air_spring", "band_cholesky", "band_solve",
           "irregular_contact_geometry", "DIAG_WHEEL", "DIAG_RODAL", "LAW_IDS"]   # LAW_IDS: the creep laws by number (raildyn.contact.creep, 0-6)

# Columns of the per-wheel diagnostics array (n_rodales, 2, len(DIAG_WHEEL)); wheel 0 left, 1 right.
DIAG_WHEEL = ("Q", "Y", "N", "contact_angle", "xi", "eta", "spin", "X", "T", "M", "a", "b")
# Columns of the per-rodal diagnostics array (n_rodales, len(DIAG_RODAL)).
DIAG_RODAL = ("w", "theta", "psi", "a_nc", "u_contact")

# Columns of the smoothed contact table (raildyn.contact.geometry.SMOOTHED order), followed by
# the first derivatives of w and θ as two more piecewise cubics (their "derivatives" are Γw″, Γθ″;
# see NonlinearSystem), so that one call of evaluate_ppoly_uniform_into gives Γ, Γ′ and Γ″.
_W, _TH, _GL, _GR, _RL, _RR, _EL, _ER = 0, 1, 3, 4, 5, 6, 7, 8
_CXL, _CXR, _CYL, _CYR = 13, 14, 15, 16
_W1, _TH1 = 17, 18
N_TABLE_COLUMNS = 19
# Columns of the rails' irregularity splines (raildyn.simulation.excitation): y_L, y_R, z_L,
# z_R [m], then their s-derivatives as cubics, so that one evaluation gives the positions,
# their first (values 4-7 or derivatives 0-3) and second (derivatives 4-7) s-derivatives.
N_RAIL_COLUMNS = 8
N_WORK_ROWS_EXTRA = 26
"""Rows of the kernel's work array beyond the nd of the mass band (see _forces)."""

# fp (float parameters) slots
FP = ("speed", "gravity", "r0", "e0", "combined_modulus", "shear_modulus", "poisson", "mu",
      "correction", "kappa", "w_uu", "w_psipsi", "gamma_slope", "conicity", "gamma0", "f11",
      "f22", "f23", "f33", "kpsi", "dpsi", "kphi", "dphi", "dpitch", "ld_ks", "ld_d",
      "kink_amp", "kink_pos", "kink_len", "u_max", "spin_radius", "irr_x0", "irr_dx")
# ip (integer parameters) slots
IP = ("n", "keep_roll", "contact_mode", "air_model", "has_ld", "solid", "has_kink",
      "base_nish", "base_ld", "n_internal", "gravity_roll", "has_irr")
_F = {k: i for i, k in enumerate(FP)}
_I = {k: i for i, k in enumerate(IP)}


@numba.njit(cache=True)
def band_cholesky(B, bw):
    """In-place Cholesky factor L (M = L Lᵀ) of a symmetric band matrix in lower band storage
    (``B[i, i − j]`` = M_ij for 0 ≤ i − j ≤ bw). On return ``B[i, i − j]`` = L_ij below the
    diagonal and ``B[i, 0]`` = 1 / L_ii: the inverse diagonal turns the divisions of the
    factorisation and of :func:`band_solve` into multiplications, off the critical path.
    Returns False (and stops) if M is not positive definite."""
    n = B.shape[0]
    for i in range(n):
        j0 = i - bw if i - bw > 0 else 0
        for j in range(j0, i):
            s = B[i, i - j]
            k0 = j - bw if j - bw > j0 else j0
            for k in range(k0, j):
                s -= B[i, i - k] * B[j, j - k]
            B[i, i - j] = s * B[j, 0]
        s = B[i, 0]
        for k in range(j0, i):
            s -= B[i, i - k] * B[i, i - k]
        if s <= 0.0:
            return False
        B[i, 0] = 1.0 / math.sqrt(s)
    return True


@numba.njit(cache=True)
def band_solve(B, bw, x):
    """Solve L Lᵀ x = b in place (x holds b on entry) with the factor of :func:`band_cholesky`."""
    n = B.shape[0]
    for i in range(n):
        s = x[i]
        j0 = i - bw if i - bw > 0 else 0
        for j in range(j0, i):
            s -= B[i, i - j] * x[j]
        x[i] = s * B[i, 0]
    for i in range(n - 1, -1, -1):
        s = x[i]
        j1 = i + bw if i + bw < n - 1 else n - 1
        for j in range(i + 1, j1 + 1):
            s -= B[j, j - i] * x[j]
        x[i] = s * B[i, 0]


# ---------------------------------------------------------------------------------------------
# contact geometry evaluation

@numba.njit(cache=True)
def _kink(s, amp, pos, length):
    """Kink offset y_p(s) and its first two s-derivatives (raildyn.track.kinematics.kink_offset)."""
    xi = (s - pos) / length
    if xi < 0.0 or xi > 1.0:
        return 0.0, 0.0, 0.0
    w = 2.0 * math.pi / length
    ph = 2.0 * math.pi * xi
    return 0.5 * amp * (1.0 - math.cos(ph)), 0.5 * amp * w * math.sin(ph), \
        0.5 * amp * w * w * math.cos(ph)


@numba.njit(cache=True, inline="always")
def _rail_constraint(hL, hL1, hL2, hR, hR1, hR2, udL, udR, yLdd, yRdd, zL, zR, zLd, zRd, zLdd,
                     zRdd, e0):
    """Rodal lift w and roll θ on an irregular track, with their u-derivatives and rates.

    The rigid contact table gives w = Γw(u), θ = Γθ(u) for rails at their nominal place. It
    is split into the lifts of the two contact sides, h_L = Γw + e0 Γθ and
    h_R = Γw − e0 Γθ (the rise of the wheelset at ±e0, e0 the nominal half distance of the
    contact points), and each side is read at the wheel's displacement relative to its own
    rail, u_L = u − y_L, u_R = u − y_R (``hL`` … ``hR2``: h and its first two u-derivatives
    there). The rails' vertical positions z_L, z_R add to the sides' lifts:

        w = (h_L + h_R)/2 + (z_L + z_R)/2,   θ = (h_L − h_R + z_L − z_R) / (2 e0).

    Without irregularities (u_L = u_R = u, z = 0) this is exactly Γw(u), Γθ(u); for a pure
    alignment (y_L = y_R = a) it is Γw(u − a), Γθ(u − a). What it neglects, for a gauge
    variation Δg = y_L − y_R: the table is computed at the nominal gauge, so the coupling of
    the two contacts through the wheelset roll at the changed gauge (the roll moves both
    contact points, by r0 Δθ), and the shift of the contact jumps with the gauge, are not
    represented. Against tables computed at the changed gauge (S1002 on UIC60 1:40, |u| ≤ 4
    mm): Δr within 3 µm at Δg = +1 mm and 0.04 mm at −2 mm, θ within 1 %; at +2 mm the
    contact jump near u = 4.9 mm moves and Δr errs by up to 0.45 mm next to it (r.m.s.
    0.07 mm; tests/unit/test_irregular_track.py). The rail plane's roll by the cross level
    θc = (z_L − z_R)/(2 e0) enters in the caller (:func:`rhs_core`): the lookups at
    u − y_i + r0 θc and the lift θc u_rel of the tilted rail heads (first order in θc, as the
    linear model); the contact angles themselves stay those of the nominal rail plane, and the
    rails' yaw y_i′ and pitch z_i′ do not enter the table (solved in the cross-section, as for
    the running gear's own yaw).

    ``udL``, ``udR``: u̇ − ẏ_L, u̇ − ẏ_R [m/s]; ``yLdd``, ``yRdd``, ``zL`` … ``zRdd``: the rails'
    accelerations, positions, rates and accelerations [m/s², m, m/s, m/s²].

    Returns
    -------
    w, θ, ∂w/∂u, ∂θ/∂u, ∂²w/∂u², ∂²θ/∂u², ẇ, θ̇, a_w, a_θ
        with ẅ = (∂w/∂u) ü + a_w and θ̈ = (∂θ/∂u) ü + a_θ [m, rad, -, rad/m, 1/m, rad/m²,
        m/s, rad/s, m/s², rad/s²].
    """
    k = 0.5 / e0
    w = 0.5 * (hL + hR) + 0.5 * (zL + zR)
    th = k * (hL - hR + zL - zR)
    w1 = 0.5 * (hL1 + hR1)
    th1 = k * (hL1 - hR1)
    w2 = 0.5 * (hL2 + hR2)
    th2 = k * (hL2 - hR2)
    rL = hL1 * udL
    rR = hR1 * udR
    wd = 0.5 * (rL + rR + zLd + zRd)
    thd = k * (rL - rR + zLd - zRd)
    aL = hL2 * udL * udL - hL1 * yLdd
    aR = hR2 * udR * udR - hR1 * yRdd
    aw = 0.5 * (aL + aR + zLdd + zRdd)
    ath = k * (aL - aR + zLdd - zRdd)
    return w, th, w1, th1, w2, th2, wd, thd, aw, ath


@numba.njit(cache=True, inline="always")
def irregular_contact_geometry(ival, ider, gval, gder, gvalR, gderR, uc, ucd, rate, r0, e0,
                               mode, tab_x0, tab_dx, tab_c, w_uu, kappa):
    """A running gear's rigid-contact geometry on irregular track (the rails' splines already
    evaluated under it), for both nonlinear kernels.

    Each wheel's side of the contact table is read at its displacement relative to its own
    rail (:func:`_rail_constraint`), the cross level rolls the rail cross-section by
    θc = (z_L − z_R)/(2 e0) and tilts both rail heads (the lift θc u_rel).

    Parameters
    ----------
    ival, ider : ndarray (8,)
        The rails' spline values and s-derivatives at the gear's distance
        (:mod:`raildyn.simulation.excitation`: y_L, y_R, z_L, z_R [m], then their slopes).
    gval, gder, gvalR, gderR : ndarray (19,)
        Work rows: filled with the left wheel's and the right wheel's table lookups
        (``mode`` 0).
    uc, ucd : float
        Lateral displacement [m] and velocity [m/s] of the gear from the (kinked) track
        centre line.
    rate : float
        V [m/s] (0: a standing train, whose rails have no rates).
    r0, e0 : float
        Nominal rolling radius and half distance of the contact points [m].
    mode : int
        0 contact table (``tab_x0``, ``tab_dx``, ``tab_c``), 1 Joly (``w_uu`` [1/m],
        ``kappa`` [rad/m]).

    Returns
    -------
    w, th, w1, th1, w2, th2, wd, thd, aw, ath, uL, uR, zLd, zRd, thc, thcd, urel
        The lift w and roll θ, their first and second u-derivatives, rates and the
        acceleration terms of :func:`_rail_constraint` (cross level included); the lookups
        uL, uR [m]; the rails' vertical rates [m/s]; θc [rad], θ̇c [rad/s]; u_rel = u − y_a
        + r0 θc [m].
    """
    yLd = rate * ider[0]
    yRd = rate * ider[1]
    zLd = rate * ider[2]
    zRd = rate * ider[3]
    yLdd = rate * rate * ider[4]
    yRdd = rate * rate * ider[5]
    zLdd = rate * rate * ider[6]
    zRdd = rate * rate * ider[7]
    # the cross level rolls the rail cross-section by θc = (z_L − z_R)/(2 e0): the
    # wheelset centre, r0 above the rail plane, sits r0 θc to the low side of the
    # rails' own lateral coordinate (the table's u is measured in the rail plane)
    thc = 0.5 * (ival[2] - ival[3]) / e0
    thcd = 0.5 * (zLd - zRd) / e0
    thcdd = 0.5 * (zLdd - zRdd) / e0
    uL = uc - ival[0] + r0 * thc
    uR = uc - ival[1] + r0 * thc
    udL = ucd - yLd + r0 * thcd
    udR = ucd - yRd + r0 * thcd
    yLdd -= r0 * thcdd
    yRdd -= r0 * thcdd
    # each wheel's side of the contact at its own rail: left-wheel quantities at
    # u − y_L, right-wheel ones at u − y_R (see _rail_constraint)
    if mode == 0:
        _ppoly_into(gval, gder, tab_x0, tab_dx, tab_c, uL)
        _ppoly_into(gvalR, gderR, tab_x0, tab_dx, tab_c, uR)
        wL = gval[_W] + e0 * gval[_TH]
        wL1 = gval[_W1] + e0 * gval[_TH1]
        wL2 = gder[_W1] + e0 * gder[_TH1]
        wR = gvalR[_W] - e0 * gvalR[_TH]
        wR1 = gvalR[_W1] - e0 * gvalR[_TH1]
        wR2 = gderR[_W1] - e0 * gderR[_TH1]
    else:
        # Joly: Γw ± e0 Γθ = ½ w_uu u² ± e0 κ u per side
        wL = 0.5 * w_uu * uL * uL + e0 * kappa * uL
        wL1 = w_uu * uL + e0 * kappa
        wL2 = w_uu
        wR = 0.5 * w_uu * uR * uR - e0 * kappa * uR
        wR1 = w_uu * uR - e0 * kappa
        wR2 = w_uu
    w, th, w1, th1, w2, th2, wd, thd, aw, ath = _rail_constraint(
        wL, wL1, wL2, wR, wR1, wR2, udL, udR, yLdd, yRdd, ival[2], ival[3], zLd, zRd,
        zLdd, zRdd, e0)
    # ... and tilts both rail heads by θc: each side's lift gains θc u_rel, so w gains
    # θc u_rel (θ does not) — the weight's component down the rolled rail plane, the
    # linear model's −W θc (docs/linear_response.md); u_rel = u − y_a + r0 θc
    urel = uc - 0.5 * (ival[0] + ival[1]) + r0 * thc
    ureld = 0.5 * (udL + udR)
    w += thc * urel
    w1 += thc
    wd += thc * ureld + thcd * urel
    aw += thcdd * urel + 2.0 * thcd * ureld - thc * 0.5 * (yLdd + yRdd)
    return w, th, w1, th1, w2, th2, wd, thd, aw, ath, uL, uR, zLd, zRd, thc, thcd, urel


# ---------------------------------------------------------------------------------------------
# the right-hand side

@numba.njit(cache=True)
def _forces(t, x, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0, track_arrays,
            tab_x0, tab_dx, tab_c, pos_q, pos_v, pos_s, law, xdot, work, diag_w, diag_r,
            want_diag, static, warm):
    """Generalised forces Q (in ``work[2, :nd]``, model coordinate order) and internal-state
    rates (``work[3, :ns]``) at (t, x); the arguments are those of :func:`rhs_core`.

    Also stores per rodal the u-dependent mass m Γw′² + I_x Γθ′² (``work[16 + nd, j]``), its
    u-derivative (``work[17 + nd, j]``), the normal forces found (``work[19 + nd, 2j:2j+2]``)
    and the slopes dT/dN of the creep law at them (``work[20 + nd, 2j:2j+2]``).
    ``warm = 1`` starts the normal-force Newton from ``work[18 + nd, 2j:2j+2]`` with the
    slopes ``work[21 + nd, 2j:2j+2]`` instead of the creep-free solution (the Jacobian's
    perturbed calls start from the unperturbed forces: same root, fewer iterations);
    ``warm = 2`` starts it from the previous call's normal forces and slopes when both forces
    are positive (consecutive integrator calls are close: same root to the Newton tolerance,
    fewer iterations). ``static`` and ``want_diag``
    as in :func:`rhs_core`.
    Returns the number of wheels with a negative normal force (lift-off).
    """
    n = ip[0]
    nc = n - 1
    nd = 4 * n - 1
    keep_roll = ip[1]
    mode = ip[2]
    air = ip[3]
    has_ld = ip[4]
    solid = ip[5]
    has_kink = ip[6]
    base_nish = ip[7]
    base_ld = ip[8]
    ns = ip[9]
    gravity_roll = ip[10]
    has_irr = ip[11]
    V = fp[0]
    g = fp[1]
    r0 = fp[2]
    e0 = fp[3]
    Estar = fp[4]
    Gm = fp[5]
    nu = fp[6]
    mu = fp[7]
    corr = fp[8]

    q = work[0, :nd]
    v = work[1, :nd]
    Q = work[2, :nd]
    sdot = work[3, :ns + 1]
    sint = work[5, :ns + 1]
    gval = work[6, :N_TABLE_COLUMNS]
    gder = work[7, :N_TABLE_COLUMNS]
    wk = work[8, :32]
    # irregular track: the right wheel's table lookup and the rails' splines (8 columns)
    gvalR = work[22 + nd, :N_TABLE_COLUMNS]
    gderR = work[23 + nd, :N_TABLE_COLUMNS]
    ival = work[24 + nd, :N_RAIL_COLUMNS]
    ider = work[25 + nd, :N_RAIL_COLUMNS]
    for i in range(nd):
        q[i] = x[pos_q[i]]
        v[i] = 0.0 if static else x[pos_v[i]]
        Q[i] = 0.0
    for i in range(ns):
        sint[i] = x[pos_s[i]]
        sdot[i] = 0.0

    # track-frame angles and rates at every coupling (raildyn.track.kinematics.frame_angles)
    ang = work[9 + nd:15 + nd, :n]
    sj_all = work[15 + nd, :n]
    for j in range(n):
        sj_all[j] = s0[j] + V * t
    angles_by_distance_into(sj_all, track_arrays[0], track_arrays[1], track_arrays[2],
                            track_arrays[3], track_arrays[4], track_arrays[5],
                            track_arrays[6][0], ang)
    for j in range(n):
        # rows (κ, κ', αz, αx, αx', αx'') by distance -> (αz, α̇z, α̈z, αx, α̇x, α̈x) in time
        kap = ang[0, j]
        kap1 = ang[1, j]
        ang[0, j] = ang[2, j]
        ang[1, j] = V * kap
        ang[2, j] = V * V * kap1
        ang[4, j] *= V
        ang[5, j] *= V * V
    # per-coupling specific forces of the frames (along frame y and z), a_nc
    iy0 = 0
    iz0 = n
    ip0 = 2 * n
    iu0 = 3 * n - 1

    # ---- carbodies: frame loads --------------------------------------------------------------
    for k in range(nc):
        a = cars[k, 0]
        h = cars[k, 1]
        m = cars[k, 2]
        Ix = cars[k, 3]
        Iz = cars[k, 5]
        sy = 0.0
        sz = 0.0
        for jj in (k, k + 1):
            ax = ang[3, jj]
            sy -= 0.5 * (V * ang[1, jj] * math.cos(ax) + g * math.sin(ax))
            sz += 0.5 * (V * ang[1, jj] * math.sin(ax) - g * math.cos(ax))
        tr = -Ix * 0.5 * (ang[5, k] + ang[5, k + 1])
        ty = -Iz * 0.5 * (ang[2, k] + ang[2, k + 1])
        fl = m * sy
        Q[iy0 + k] += 0.5 * fl - ty / a
        Q[iy0 + k + 1] += 0.5 * fl + ty / a
        if gravity_roll == 1:
            # [model] carbody_gravity_roll: the frame's specific force (sy, sz) on the centre
            # of mass h above the articulation line, at (−h sin φ, h cos φ) in the frame:
            # Q_φ = −m h (sy cos φ + sz sin φ); on straight track m g h sin φ (linear: −m g h)
            phk = q[ip0 + k]
            Q[ip0 + k] += -h * m * (sy * math.cos(phk) + sz * math.sin(phk)) + tr
        else:
            Q[ip0 + k] += -h * fl + tr
        Q[iz0 + k] += 0.5 * m * sz
        Q[iz0 + k + 1] += 0.5 * m * sz

    # ---- rodales: geometry, frame loads, suspension, contact ---------------------------------
    nlift = 0
    # alignment y_a and its slope y_a' under the end couplings (rodales 0 and n − 1), kept from
    # the rodal loop's rail evaluation for the end restraints below
    ya_end0 = 0.0
    ya1_end0 = 0.0
    ya_end1 = 0.0
    ya1_end1 = 0.0
    for j in range(n):
        mr = rods[j, 0]
        Ixr = rods[j, 1]
        Izr = rods[j, 2]
        Iyr = rods[j, 3]
        kcar = int(rods[j, 4])
        b = rods[j, 5]
        c = rods[j, 6]
        ky = rods[j, 7]
        dy = rods[j, 8]
        kz = rods[j, 9]
        dz = rods[j, 10]
        iu = iu0 + j
        sj = s0[j] + V * t
        yk = 0.0
        yk1 = 0.0
        yk2 = 0.0
        if has_kink:
            yk, yk1, yk2 = _kink(sj, fp[26], fp[27], fp[28])
        uc = q[iu] - yk
        ucd = v[iu] - V * yk1
        # rodal yaw: guidance rows + ψ0 (eq. 5.28-5.29)
        g0 = gstart[j]
        psi = 0.0
        psid = 0.0
        for i in range(3):
            psi += gcoef[j, i] * q[g0 + i]
            psid += gcoef[j, i] * v[g0 + i]
        if j == 0:
            psi0 = -(ang[0, 2] + ang[0, 0] - 2.0 * ang[0, 1]) * 0.25
            psi0d = -(ang[1, 2] + ang[1, 0] - 2.0 * ang[1, 1]) * 0.25
            psi0dd = -(ang[2, 2] + ang[2, 0] - 2.0 * ang[2, 1]) * 0.25
        elif j == n - 1:
            psi0 = -(ang[0, n - 1] + ang[0, n - 3] - 2.0 * ang[0, n - 2]) * 0.25
            psi0d = -(ang[1, n - 1] + ang[1, n - 3] - 2.0 * ang[1, n - 2]) * 0.25
            psi0dd = -(ang[2, n - 1] + ang[2, n - 3] - 2.0 * ang[2, n - 2]) * 0.25
        else:
            psi0 = (ang[0, j + 1] + ang[0, j - 1] - 2.0 * ang[0, j]) * 0.25
            psi0d = (ang[1, j + 1] + ang[1, j - 1] - 2.0 * ang[1, j]) * 0.25
            psi0dd = (ang[2, j + 1] + ang[2, j - 1] - 2.0 * ang[2, j]) * 0.25
        psi += psi0
        psid += psi0d
        # constraint functions
        uL = uc
        uR = uc
        zLd = 0.0
        zRd = 0.0
        aw = 0.0
        ath = 0.0
        uc_out = uc
        thc = 0.0
        thcd = 0.0
        if has_irr == 1:
            # rails under rodal j at its own distance s_j (the delay between running gears
            # is their spacing / V): y_L, y_R, z_L, z_R, their rates V d/ds and
            # accelerations V² d²/ds² (a standing train, static = True, sees no rates)
            _ppoly_into(ival, ider, fp[31], fp[32], track_arrays[7], sj)
            if j == 0:
                ya_end0 = 0.5 * (ival[0] + ival[1])
                ya1_end0 = 0.5 * (ider[0] + ider[1])
            if j == n - 1:
                ya_end1 = 0.5 * (ival[0] + ival[1])
                ya1_end1 = 0.5 * (ider[0] + ider[1])
            (w, th, w1, th1, w2, th2, wd, thd, aw, ath, uL, uR, zLd, zRd, thc, thcd,
             urel) = irregular_contact_geometry(ival, ider, gval, gder, gvalR, gderR, uc,
                                                ucd, 0.0 if static else V, r0, e0, mode,
                                                tab_x0, tab_dx, tab_c, fp[10], fp[9])
            wpsi = 0.0
            if mode == 1:
                w += 0.5 * fp[11] * psi * psi
                wpsi = fp[11] * psi
            uc_out = urel
        elif mode == 0:
            _ppoly_into(gval, gder, tab_x0, tab_dx, tab_c, uc)
            w = gval[_W]
            w1 = gval[_W1]
            w2 = gder[_W1]
            th = gval[_TH]
            th1 = gval[_TH1]
            th2 = gder[_TH1]
            wpsi = 0.0
        else:
            w = 0.5 * fp[10] * uc * uc + 0.5 * fp[11] * psi * psi
            w1 = fp[10] * uc
            w2 = fp[10]
            th = fp[9] * uc
            th1 = fp[9]
            th2 = 0.0
            wpsi = fp[11] * psi
        if has_irr == 0:
            thd = th1 * ucd
            wd = w1 * ucd
        ax = ang[3, j]
        axd = ang[4, j]
        sy = -(V * ang[1, j] * math.cos(ax) + g * math.sin(ax))
        sz = V * ang[1, j] * math.sin(ax) - g * math.cos(ax)
        # inertia terms of the u-dependent mass: velocity term and kink forcing
        mvar = mr * w1 * w1 + Ixr * th1 * th1
        work[16 + nd, j] = mvar
        work[17 + nd, j] = 2.0 * (mr * w1 * w2 + Ixr * th1 * th2)
        if has_irr == 1:
            # ẅ = w1 ü + aw, θ̈ = th1 ü + ath (moving rails: aw, ath hold their rates)
            Q[iu] -= mr * w1 * aw + Ixr * th1 * ath
        else:
            Q[iu] -= (mr * w1 * w2 + Ixr * th1 * th2) * ucd * ucd
        Q[iu] += mvar * V * V * yk2
        # frame loads on the rodal
        Q[iu] += mr * sy + w1 * mr * sz - th1 * Ixr * ang[5, j]
        tpsi = -Izr * (ang[2, j] + psi0dd)
        tpsi += wpsi * mr * sz
        # gyroscopic couple of the spinning wheels (signs as the linear model's body element)
        spin_rate = V / r0
        tth = Iyr * spin_rate * (psid + ang[1, j])
        tpsi -= Iyr * spin_rate * (thd + axd)
        Q[iu] += th1 * tth

        # ---- air springs of rodal j under car kcar ----
        offp = 0.5 * (ang[3, kcar] + ang[3, kcar + 1]) - ax
        offpd = 0.5 * (ang[4, kcar] + ang[4, kcar + 1]) - axd
        phr = q[ip0 + kcar] + offp
        phrd = v[ip0 + kcar] + offpd
        # the rodal's roll seen by its air springs: all of θ when it is kept in the suspension
        # terms, else only the track's roll θc by the cross level (as the design cant, which
        # rolls the rodal's frame, is always seen; the linear model's air-spring input)
        ths = keep_roll * th + (1.0 - keep_roll) * thc
        thsd = keep_roll * thd + (1.0 - keep_roll) * thcd
        dl = q[iy0 + j] - b * phr - q[iu] + b * ths
        dld = v[iy0 + j] - b * phrd - v[iu] + b * thsd
        dzz = q[iz0 + j] - w
        dzd = v[iz0 + j] - wd
        dr = phr - ths
        drd = phrd - thsd
        Fl = 2.0 * (ky * dl + dy * dld)
        if air == 1:
            k1 = rods[j, 11]
            k2 = rods[j, 12]
            k3 = rods[j, 13]
            cn = rods[j, 14]
            xl = dzz + c * dr
            xr = dzz - c * dr
            il = base_nish + 2 * j
            FL, sdot[il] = nishimura_air_spring(xl, sint[il], k1, k2, k3, cn)
            FR, sdot[il + 1] = nishimura_air_spring(xr, sint[il + 1], k1, k2, k3, cn)
            Fz = FL + FR
            Mr = c * (FL - FR)
        else:
            Fz = 2.0 * (kz * dzz + dz * dzd)
            Mr = 2.0 * c * c * (kz * dr + dz * drd)
        Q[iy0 + j] -= Fl
        Q[ip0 + kcar] -= -b * Fl + Mr
        Q[iz0 + j] -= Fz
        Q[iu] -= (-1.0 + keep_roll * b * th1) * Fl - w1 * Fz - keep_roll * th1 * Mr
        tpsi += wpsi * Fz

        # ---- wheel-rail contact ----
        # vertical and roll rows of the eliminated w, θ (multipliers, eq. 5.19)
        uddc = 0.0
        if want_diag < 0:
            uddc = xdot[pos_v[iu]] - V * V * yk2
        if has_irr == 1:
            Rw = mr * (aw + w1 * uddc) - Fz - mr * sz
            Rt = Ixr * (ath + th1 * uddc + ang[5, j]) - (Mr - b * Fl) - tth
        else:
            Rw = mr * (w2 * ucd * ucd + w1 * uddc) - Fz - mr * sz
            Rt = Ixr * (th2 * ucd * ucd + th1 * uddc + ang[5, j]) - (Mr - b * Fl) - tth
        # per wheel: geometry and creepages (they do not depend on the normal forces)
        for wi in range(2):
            # the wheel's table lookup and its velocities for the creepages; on an
            # irregular track (the rails stand still, the contact point runs along them):
            # - the right wheel's side is looked up at u − y_R;
            # - vertically, the rail under the wheel rises at ż_i = V z_i′: on the rail
            #   sloped by z_i′ the contact point lies r z_i′ ahead of the axle, where the
            #   wheel's rotation V/r gives the material point −V z_i′, so ẇ − ż_i enters;
            # - laterally, u̇ − V ψ stays as it is: the relative velocity u̇ − V y_i′ and the
            #   yaw relative to the rail ψ − y_i′ give (u̇ − V y_i′)/V − (ψ − y_i′) (the
            #   rail's lateral rate is cancelled by its yaw); the roll rate θ̇ (following
            #   the cross level) enters through the contact's r θ̇ as before
            ucd_w = ucd
            wd_w = wd
            uc_w = uc
            gv = gval
            if has_irr == 1:
                wd_w = wd - (zLd if wi == 0 else zRd)
                uc_w = uL if wi == 0 else uR
                if wi == 1:
                    gv = gvalR
            if mode == 0:
                gam, rr, ee = gv[_GL + wi], gv[_RL + wi], gv[_EL + wi]
                cx, cy = gv[_CXL + wi], gv[_CYL + wi]
            else:
                gam = rr = ee = cx = cy = 0.0
            # wheel spin: a solid axle turns both wheels at one rate, V/r_c (r_c the centred
            # rolling radius), so ξx keeps its Δr/r term; an independent wheel turns at V/r_i
            # of its own contact (thesis, docs/design.md §5) and has X = 0
            wheel_contact_state(wk, wi, mode, law, V, ucd_w, wd_w, uc_w, psi, psid + ang[1, j],
                                thd, th, gam, rr, ee, cx, cy, fp[30], solid, Estar, nu, r0, e0,
                                fp[14], fp[12], fp[13])
        # normal forces from the vertical and roll balance (eq. 5.19, wheel_rail.normal_forces),
        # started from the Jacobian's unperturbed call (warm 1) or the previous call (warm 2)
        if warm == 1:
            start = True
            NL0 = work[18 + nd, 2 * j]
            NR0 = work[18 + nd, 2 * j + 1]
            dTL0 = work[21 + nd, 2 * j]
            dTR0 = work[21 + nd, 2 * j + 1]
        elif warm == 2 and work[19 + nd, 2 * j] > 0.0 and work[19 + nd, 2 * j + 1] > 0.0:
            start = True
            NL0 = work[19 + nd, 2 * j]
            NR0 = work[19 + nd, 2 * j + 1]
            dTL0 = work[20 + nd, 2 * j]
            dTR0 = work[20 + nd, 2 * j + 1]
        else:
            start = False
            NL0 = NR0 = dTL0 = dTR0 = 0.0
        (NL, NR, dTL, dTR, XL, TL, ML, haL, hbL, XR, TR, MR, haR, hbR) = normal_forces(
            wk, Rw, Rt, start, NL0, NR0, dTL0, dTR0, mode, law, law, Gm, mu, corr, fp[15],
            fp[16], fp[17], fp[18], solid, 0)
        work[19 + nd, 2 * j] = NL
        work[19 + nd, 2 * j + 1] = NR
        work[20 + nd, 2 * j] = dTL
        work[20 + nd, 2 * j + 1] = dTR
        # generalised forces of the creep forces (virtual work along the slip velocities)
        qu, qpsi, nl_j = contact_generalised_forces(wk, mode, th1, w1, 0.0, 0.0, NL, NR, XL, TL,
                                                    ML, haL, hbL, XR, TR, MR, haR, hbR,
                                                    want_diag, diag_w, j)
        nlift += nl_j
        if want_diag != 0:
            diag_r[j, 0] = w
            diag_r[j, 1] = th
            diag_r[j, 2] = psi
            diag_r[j, 3] = V * ang[1, j] * math.cos(ax) + g * math.sin(ax)
            diag_r[j, 4] = uc_out
        Q[iu] += qu
        tpsi += qpsi
        for i in range(3):
            Q[g0 + i] += gcoef[j, i] * tpsi

    # ---- inter-car joints j = 1..n-2 (between car j-1 and car j at E_j) ------------------------
    for j in range(1, n - 1):
        a0 = cars[j - 1, 0]
        a1 = cars[j, 0]
        db = (q[j + 1] - q[j]) / a1 - (q[j] - q[j - 1]) / a0 \
            + 0.5 * (ang[0, j + 1] - ang[0, j - 1])
        dbd = (v[j + 1] - v[j]) / a1 - (v[j] - v[j - 1]) / a0 \
            + 0.5 * (ang[1, j + 1] - ang[1, j - 1])
        if has_ld:
            dd = fp[25]
            il = base_ld + j - 1
            F = fp[24] * (dd * db - sint[il])
            sdot[il] = damper_curve_velocity(F, ld_v, ld_f)
            My = 2.0 * dd * F
        else:
            My = fp[19] * db + fp[20] * dbd
        # rows of Δβ: y_{j+1}/a1 − y_j (1/a1 + 1/a0) + y_{j−1}/a0
        Q[j + 1] -= My / a1
        Q[j] += My * (1.0 / a1 + 1.0 / a0)
        Q[j - 1] -= My / a0
        dph = q[ip0 + j] - q[ip0 + j - 1] + 0.5 * (ang[3, j + 1] - ang[3, j - 1])
        dphd = v[ip0 + j] - v[ip0 + j - 1] + 0.5 * (ang[4, j + 1] - ang[4, j - 1])
        Mx = fp[21] * dph + fp[22] * dphd
        Q[ip0 + j] -= Mx
        Q[ip0 + j - 1] += Mx
        # relative pitch: (z_j − z_{j+1})/a1 − (z_{j−1} − z_j)/a0
        dpd = (v[iz0 + j] - v[iz0 + j + 1]) / a1 - (v[iz0 + j - 1] - v[iz0 + j]) / a0
        Mp = fp[23] * dpd
        Q[iz0 + j] -= Mp * (1.0 / a1 + 1.0 / a0)
        Q[iz0 + j + 1] += Mp / a1
        Q[iz0 + j - 1] += Mp / a0

    # ---- end restraints ----------------------------------------------------------------------
    for e in range(2):
        if ends[e, 4] == 0.0:
            continue
        if e == 0:
            jy = 0
            k = 0
            off = 0.5 * (ang[0, 1] - ang[0, 0])
            offd = 0.5 * (ang[1, 1] - ang[1, 0])
        else:
            jy = n - 1
            k = n - 2
            off = 0.5 * (ang[0, n - 2] - ang[0, n - 1])
            offd = 0.5 * (ang[1, n - 2] - ang[1, n - 1])
        a = cars[k, 0]
        # the restraint (a coupled vehicle) rides on the rails under its articulation: over
        # irregular track its anchor follows the alignment y_a there and the track yaw y_a'
        # (its yaw damper acts on the absolute yaw rate), as in the linear model's element
        # (zero on a perfect track: the rodal loop left them at 0)
        ya = ya_end0 if e == 0 else ya_end1
        ya1 = ya1_end0 if e == 0 else ya1_end1
        yad = 0.0 if static else V * ya1
        F = ends[e, 0] * (q[jy] - ya) + ends[e, 1] * (v[jy] - yad)
        Q[jy] -= F
        be = (q[k + 1] - q[k]) / a + off - ya1
        bed = (v[k + 1] - v[k]) / a + offd
        My = ends[e, 2] * be + ends[e, 3] * bed
        Q[k + 1] -= My / a
        Q[k] += My / a

    if static:
        for i in range(nd):
            xdot[pos_q[i]] = Q[i]
        for i in range(ns):
            xdot[pos_s[i]] = sdot[i]
    return nlift


@numba.njit(cache=True, inline="always")
def _run_time(value, known):
    """``value`` as a run-time integer (``known``: any integer the caller has at run time).
    numba compiles a function once per literal argument of each call site (a ``0`` or
    ``False`` passed from compiled code is a literal type), so the kernels' own calls pass
    their flags through this: one compiled force pass per kernel (this one's :func:`_forces`
    was compiled four times, the topology kernel's six), minutes of a new machine's first
    compile."""
    return value + 0 * known


@numba.njit(cache=True)
def rhs_core(t, x, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0, track_arrays,
             tab_x0, tab_dx, tab_c, mband0, bw, perm, pos_q, pos_v, pos_s,
             law, xdot, work, diag_w, diag_r, want_diag, static):
    """dx/dt of the nonlinear model (see the module docstring); fills ``xdot``.

    ``static = True`` returns instead, in ``xdot``'s q slots, the generalised forces at zero
    velocity (the static residual) and in its s slots the internal-state rates.
    ``want_diag`` fills ``diag_w`` (per wheel) and ``diag_r`` (per rodal) with the contact
    quantities of :data:`DIAG_WHEEL`, :data:`DIAG_RODAL`; a negative ``want_diag`` also uses
    the accelerations already in ``xdot`` for the normal forces (post-processing pass).
    Returns the number of wheels with a negative normal force (lift-off).
    """
    nlift = _forces(t, x, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0,
                    track_arrays, tab_x0, tab_dx, tab_c, pos_q, pos_v, pos_s, law, xdot, work,
                    diag_w, diag_r, want_diag, static, _run_time(2, ip[0]))
    if static or want_diag < 0:
        return nlift
    n = ip[0]
    nd = 4 * n - 1
    ns = ip[9]
    _accelerations(work, mband0, bw, perm, n, nd, 3 * n - 1)
    rhs = work[4, :nd]
    v = work[1, :nd]
    sdot = work[3, :ns + 1]
    for i in range(nd):
        xdot[pos_q[perm[i]]] = v[perm[i]]
        xdot[pos_v[perm[i]]] = rhs[i]
    for i in range(ns):
        xdot[pos_s[i]] = sdot[i]
    return nlift


@numba.njit(cache=True)
def record_core(t, x, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0, track_arrays,
                tab_x0, tab_dx, tab_c, mband0, bw, perm, pos_q, pos_v, pos_s, law, xdot, work,
                diag_w, diag_r, k, X, XD, W, R):
    """One output point: the accelerations (a :func:`rhs_core` pass with the diagnostics),
    then the contact quantities with those accelerations in the normal forces (the
    post-processing pass), stored in row ``k`` of X (state), XD (ẋ), W (wheels) and R
    (rodales). Returns the number of wheels with a negative normal force."""
    nlift = 0
    want = 1
    for _ in range(2):          # one call site: numba compiles (inlines) the kernel once here
        nlift = rhs_core(t, x, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0,
                         track_arrays, tab_x0, tab_dx, tab_c, mband0, bw, perm, pos_q, pos_v,
                         pos_s, law, xdot, work, diag_w, diag_r, want,
                         _run_time(0, ip[0]) != 0)
        want = -1
    for i in range(x.shape[0]):
        X[k, i] = x[i]
        XD[k, i] = xdot[i]
    for j in range(diag_w.shape[0]):
        for w in range(diag_w.shape[1]):
            for c in range(diag_w.shape[2]):
                W[k, j, w, c] = diag_w[j, w, c]
        for c in range(diag_r.shape[1]):
            R[k, j, c] = diag_r[j, c]
    return nlift


@numba.njit(cache=True, inline="always")
def _mass_band(work, nd, bw):
    """The (nd, bw + 1) band storage of the mass matrix, packed contiguously in rows
    9 … 9 + nd of ``work`` (a contiguous view: numba then indexes it with constant strides,
    about twice as fast as the strided ``work[9:9 + nd, :bw + 1]``)."""
    return work[9:9 + nd].reshape(-1)[:nd * (bw + 1)].reshape((nd, bw + 1))


@numba.njit(cache=True)
def _accelerations(work, mband0, bw, perm, n, nd, iu0):
    """Solve M(q) a = Q for the accelerations (band order, in ``work[4, :nd]``) with the
    banded mass matrix and the u-dependent diagonal stored by :func:`_forces`; the Cholesky
    factor is left in :func:`_mass_band` (rows 9 … 9 + nd of ``work``)."""
    Q = work[2, :nd]
    B = _mass_band(work, nd, bw)
    for i in range(nd):
        for k in range(bw + 1):
            B[i, k] = mband0[i, k]
    rhs = work[4, :nd]
    for i in range(nd):
        rhs[i] = Q[perm[i]]
    for j in range(n):
        # position of u_j in the band order (the inverse permutation, stored in perm[nd:])
        B[perm[nd + iu0 + j], 0] += work[16 + nd, j]
    band_cholesky(B, bw)
    band_solve(B, bw, rhs)


# ---------------------------------------------------------------------------------------------
# Jacobian of the right-hand side

@numba.njit(cache=True, inline="always")
def _jset(J, r, c, value, band_offset):
    """Store entry (r, c) of a Jacobian kept full (``band_offset`` < 0) or in SUNDIALS' band
    storage (see :func:`jac_core`)."""
    if band_offset < 0:
        J[r, c] = value
    else:
        J[c, band_offset + r - c] = value


@numba.njit(cache=True)
def jac_core(t, x, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0, track_arrays,
             tab_x0, tab_dx, tab_c, mband0, bw, perm, pos_q, pos_v, pos_s, law, work, diag_w,
             diag_r, J, hb, typ, st_start, q_station, s_station, state_kind, state_index,
             reach, jw, xp, band_offset):
    """Banded Jacobian ∂ẋ/∂x at (t, x) into ``J``, entries within ``hb`` of the diagonal
    (the rest is left untouched): with ``band_offset`` < 0, ``J`` is the full
    n_states × n_states matrix, entry (r, c) at ``J[r, c]``; with ``band_offset`` = s ≥ 0 it
    is SUNDIALS' band storage seen as an (n_states, ldim) array, entry (r, c) at
    ``J[c, s + r − c]`` (column-major band, s the stored upper bandwidth).

    The generalised forces Q and the internal-state rates of station j depend only on the
    states of stations j − ``reach`` … j + ``reach`` (guidance rows and inter-car elements
    span three couplings), so one perturbed evaluation of Q serves every state with the same
    index inside its station, for stations 2·reach + 1 apart (a colouring of the sparsity
    pattern of ∂Q/∂x: (2·reach + 1) × (states per station) evaluations, independent of the
    train length). Forward differences with steps 1.5e-8 · max(|x_c|, typ_c); the normal-force
    Newton of the perturbed calls starts from the unperturbed normal forces. The acceleration
    rows are M⁻¹ (∂Q/∂x_c − ∂M/∂x_c a) (∂M/∂u_j: the u-dependent rodal mass), with the banded
    Cholesky factor of M; the position rows are the identity on the velocities.

    ``q_station``, ``s_station``: station of each coordinate and internal state;
    ``state_kind`` (0 position, 1 velocity, 2 internal) and ``state_index`` (its coordinate or
    internal-state number) of each state; ``st_start`` (n + 1) first state of each station;
    ``jw`` scratch (≥ 6 rows × max(n_states, nd)); ``xp`` scratch (n_states).
    """
    zero = _run_time(0, ip[0])
    n = ip[0]
    nd = 4 * n - 1
    ns = ip[9]
    nx = x.size
    iu0 = 3 * n - 1
    xd = jw[0, :nx]
    Q0 = jw[1, :nd]
    S0 = jw[2, :ns + 1]
    acc0 = jw[3, :nd]
    vec = jw[4, :nd]
    dm = jw[5, :n]
    _forces(t, x, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0, track_arrays,
            tab_x0, tab_dx, tab_c, pos_q, pos_v, pos_s, law, xd, work, diag_w, diag_r, zero,
            zero != 0, _run_time(2, ip[0]))
    for i in range(nd):
        Q0[i] = work[2, i]
    for i in range(ns):
        S0[i] = work[3, i]
    for j in range(n):
        dm[j] = work[17 + nd, j]
        work[18 + nd, 2 * j] = work[19 + nd, 2 * j]
        work[18 + nd, 2 * j + 1] = work[19 + nd, 2 * j + 1]
        work[21 + nd, 2 * j] = work[20 + nd, 2 * j]
        work[21 + nd, 2 * j + 1] = work[20 + nd, 2 * j + 1]
    _accelerations(work, mband0, bw, perm, n, nd, iu0)
    for i in range(nd):
        acc0[perm[i]] = work[4, i]
    # the Cholesky factor stays in work[9:9 + nd]: _forces does not touch those rows
    L = _mass_band(work, nd, bw)
    for c in range(nx):
        r0 = c - hb if c - hb > 0 else 0
        r1 = c + hb + 1 if c + hb + 1 < nx else nx
        for r in range(r0, r1):
            _jset(J, r, c, 0.0, band_offset)
    for i in range(nd):
        _jset(J, pos_q[i], pos_v[i], 1.0, band_offset)
    maxsize = 0
    for j in range(n):
        if st_start[j + 1] - st_start[j] > maxsize:
            maxsize = st_start[j + 1] - st_start[j]
    stride = 2 * reach + 1
    rhs = work[4, :nd]
    for r in range(stride):
        for k in range(maxsize):
            for i in range(nx):
                xp[i] = x[i]
            some = False
            for j in range(r, n, stride):
                c = st_start[j] + k
                if c < st_start[j + 1]:
                    h = 1.5e-8 * max(abs(x[c]), typ[c])
                    xp[c] = x[c] + h
                    some = True
            if not some:
                continue
            _forces(t, xp, fp, ip, cars, rods, gstart, gcoef, ends, ld_v, ld_f, s0,
                    track_arrays, tab_x0, tab_dx, tab_c, pos_q, pos_v, pos_s, law, xd, work,
                    diag_w, diag_r, zero, zero != 0, _run_time(1, ip[0]))
            for j in range(r, n, stride):
                c = st_start[j] + k
                if c >= st_start[j + 1]:
                    continue
                inv = 1.0 / (xp[c] - x[c])
                for i in range(nd):
                    d = q_station[i] - j
                    if -reach <= d <= reach:
                        vec[i] = (work[2, i] - Q0[i]) * inv
                    else:
                        vec[i] = 0.0
                if state_kind[c] == 0 and state_index[c] >= iu0:
                    ju = state_index[c] - iu0
                    vec[state_index[c]] -= dm[ju] * acc0[state_index[c]]
                for i in range(nd):
                    rhs[i] = vec[perm[i]]
                band_solve(L, bw, rhs)
                for i in range(nd):
                    row = pos_v[perm[i]]
                    if -hb <= row - c <= hb:
                        _jset(J, row, c, rhs[i], band_offset)
                for i in range(ns):
                    d = s_station[i] - j
                    row = pos_s[i]
                    if -reach <= d <= reach and -hb <= row - c <= hb:
                        _jset(J, row, c, (work[3, i] - S0[i]) * inv, band_offset)
