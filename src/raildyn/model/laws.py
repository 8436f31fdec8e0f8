"""Suspension laws: pure functions, SI units, chosen by name where alternatives exist."""

from __future__ import annotations

import numba
import numpy as np

__all__ = [
    "check_damper_curve",
    "damper_curve_force",
    "damper_curve_slope",
    "damper_curve_velocity",
    "nishimura_air_spring",
    "nishimura_maxwell",
]


@numba.njit(cache=True)
def damper_curve_force(velocity: float, velocities: np.ndarray, forces: np.ndarray) -> float:
    """Force of a hydraulic damper from its force–velocity curve [N].

    The curve is given for v ≥ 0 as points (v_i [m/s], F_i [N]) starting at (0, 0), linearly
    interpolated, continued beyond the last point with the last segment's slope, and
    odd-symmetric: F(−v) = −F(v). The force opposes nothing by itself: the caller applies it
    with the sign of its own relative velocity (F > 0 for extension at v > 0).

    Source: thesis §5.4.2 (series stiffness + damper, "rigid-front" dampers) and §5.7.
    """
    v = abs(velocity)
    n = velocities.size
    if v >= velocities[n - 1]:
        slope = (forces[n - 1] - forces[n - 2]) / (velocities[n - 1] - velocities[n - 2])
        f = forces[n - 1] + slope * (v - velocities[n - 1])
    else:
        # the segment [v_i, v_i+1) holding v (a scan: the tables have a few points, and it
        # compiles lighter than np.searchsorted in the kernels that inline it)
        i = 0
        while velocities[i + 1] <= v:
            i += 1
        t = (v - velocities[i]) / (velocities[i + 1] - velocities[i])
        f = forces[i] + t * (forces[i + 1] - forces[i])
    return f if velocity >= 0 else -f


@numba.njit(cache=True)
def damper_curve_velocity(force: float, velocities: np.ndarray, forces: np.ndarray) -> float:
    """Stroke velocity [m/s] at which the damper of the curve carries ``force`` [N]: the
    inverse of :func:`damper_curve_force` — the same odd-symmetric piecewise-linear curve read
    the other way (needs strictly increasing forces), as a series element's internal-state rate.
    """
    return damper_curve_force(force, forces, velocities)


def damper_curve_slope(velocities: np.ndarray, forces: np.ndarray) -> float:
    """Linearised damping dF/dv at v = 0 [N·s/m] (slope of the first segment)."""
    return float((forces[1] - forces[0]) / (velocities[1] - velocities[0]))


def check_damper_curve(velocities, forces, path: str) -> tuple[np.ndarray, np.ndarray]:
    """Validate a curve: ≥ 2 points, starts at (0, 0), v strictly increasing, F non-decreasing."""
    from ..errors import InputError
    v = np.asarray(velocities, float)
    f = np.asarray(forces, float)
    if v.size != f.size:
        raise InputError(path, f"velocities has {v.size} points and forces {f.size}; "
                         "they must pair up")
    if v.size < 2:
        raise InputError(path, "needs at least two points, the first (0, 0)")
    if v[0] != 0.0 or f[0] != 0.0:
        raise InputError(path, f"first point is ({v[0]:g}, {f[0]:g}); the curve must start at "
                         "(0 m/s, 0 N) (it is extended odd-symmetrically to v < 0)")
    if np.any(np.diff(v) <= 0):
        raise InputError(path, "velocities must increase strictly")
    if np.any(np.diff(f) < 0):
        raise InputError(path, "forces must not decrease with velocity (a damper dissipates)")
    return v, f


@numba.njit(cache=True)
def nishimura_air_spring(x, x_r, k1, k2, k3, c):
    """Force and internal rate of one Nishimura air spring (thesis §5.4.2, fig. 5.18).

    Topology: the effective-area stiffness k1 in parallel with the bellows stiffness k2, which
    is in series with the reservoir stiffness k3 in parallel with the orifice damping c
    (Nishimura's model as drawn in the thesis's fig. 5.18; :class:`raildyn.spec.train.
    NishimuraAirSpring`). x_r is the deflection of the k3 ∥ c branch.

    Parameters
    ----------
    x : float
        Spring compression [m].
    x_r : float
        Internal deflection [m].
    k1, k2, k3 : float
        Stiffnesses [N/m].
    c : float
        Orifice damping [N s/m].

    Returns
    -------
    F : float
        Force [N], F = k1 x + k2 (x − x_r).
    x_r_dot : float
        dx_r/dt [m/s] from c ẋ_r = k2 (x − x_r) − k3 x_r.

    Notes
    -----
    Complex stiffness K(iω) = k1 + k2 (k3 + iωc) / (k2 + k3 + iωc): k1 + k2 k3/(k2 + k3) in the
    static limit, k1 + k2 at high frequency; the dissipated power c ẋ_r² is never negative.
    """
    f2 = k2 * (x - x_r)
    return k1 * x + f2, (f2 - k3 * x_r) / c


def nishimura_maxwell(k1: float, k2: float, k3: float, c: float) -> tuple[float, float, float]:
    """The Nishimura air spring (:func:`nishimura_air_spring`) as a spring in parallel with a
    Maxwell element: (k_p [N/m], k_s [N/m], c_s [N·s/m]).

    The branch k2 in series with (k3 ∥ c) has the complex stiffness
    k2 (k3 + iωc) / (k2 + k3 + iωc) = k∞ + k_s iωc_s / (k_s + iωc_s) with
    k∞ = k2 k3 / (k2 + k3) (its static limit), k_s = k2 − k∞ = k2² / (k2 + k3) and the same
    pole, k_s / c_s = (k2 + k3) / c: c_s = c k2² / (k2 + k3)². So the whole spring is
    k_p = k1 + k∞ in parallel with (k_s in series with c_s), the linear model's element
    (``series_stiffness``, ``series_damping``); its stroke is s = (k2 + k3) x_r / k2.
    """
    k_inf = k2 * k3 / (k2 + k3)
    ks = k2 * k2 / (k2 + k3)
    return k1 + k_inf, ks, c * ks / (k2 + k3)
