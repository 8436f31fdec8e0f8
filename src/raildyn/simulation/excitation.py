"""Track irregularities for the nonlinear kernel: the rails' splines under the running gears.

The kernel (:func:`raildyn.simulation.nonlinear.rhs_core`) evaluates, at every right-hand-side
call and for every running gear j at its own distance s_j = s0_j + V t (so that the delay
between two running gears is exactly their spacing / V), the lateral and vertical positions
of the two rails y_L, y_R, z_L, z_R (:meth:`raildyn.track.irregularities.Irregularities.rails`)
with their first and second distance derivatives; the rates are V d/ds and the accelerations
V² d²/ds². The positions are interpolated by a C² cubic spline (``scipy.interpolate.
CubicSpline``, not-a-knot ends) on the irregularities' uniform grid, its coefficients
computed here once and evaluated in compiled code by
:func:`raildyn.contact.geometry.evaluate_ppoly_uniform_into` (the contact table's evaluator;
no allocation per call). The derivatives are appended as four more cubics (zero leading
coefficient), so that one evaluation returns the positions, their slopes and their second
derivatives — the C² spline keeps the rails' accelerations continuous, which the integrator
needs (an Akima spline is only C¹).

How the rails enter the contact is written in
:func:`raildyn.simulation.nonlinear._rail_constraint` (each wheel's side of the contact table
read at its displacement relative to its own rail; the rails' heights lift and roll the
running gear; the rails' rates enter the creepages as velocities of the wheels relative to
their rails).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..track.irregularities import Irregularities
from .nonlinear import N_RAIL_COLUMNS

__all__ = ["RAIL_CHANNELS", "rail_spline", "check_coverage", "is_zero", "rail_positions",
           "add_rail_positions", "faded", "faded_for", "faded_from"]

RAIL_CHANNELS = ("y_left", "y_right", "z_left", "z_right")
"""Per-rail positions in the kernel's column order [m] (y + left, z + up)."""


def is_zero(irregularities: Irregularities) -> bool:
    """True when every channel is exactly zero (the run is then the perfect-track run)."""
    return all(not np.any(getattr(irregularities, name))
               for name in ("alignment", "level", "cross_level", "gauge"))


def rail_spline(irregularities: Irregularities):
    """Coefficients of the rails' C² cubic splines for the kernel.

    Parameters
    ----------
    irregularities : Irregularities

    Returns
    -------
    x0 : float
        First grid distance [m].
    dx : float
        Grid step [m].
    coeffs : ndarray (4, n − 1, 8)
        Power-basis coefficients (highest first, ``PPoly.c`` layout) of y_L, y_R, z_L, z_R
        [m] and of their s-derivatives [-] written as cubics.
    """
    from scipy.interpolate import CubicSpline
    if not isinstance(irregularities, Irregularities):
        raise InputError("irregularities", f"got {type(irregularities).__name__}; expected "
                         "raildyn.track.irregularities.Irregularities or None")
    s = irregularities.distance
    if s.size < 4:
        raise InputError("irregularities.distance", f"has {s.size} points; the cubic "
                         "spline needs at least 4")
    rails = irregularities.rails()
    Y = np.column_stack([rails[k] for k in RAIL_CHANNELS])
    # a uniform grid in the kernel: breakpoints x0 + k dx (the grid is uniform to 1e-6)
    dx = (s[-1] - s[0]) / (s.size - 1)
    grid = s[0] + dx * np.arange(s.size)
    c = CubicSpline(grid, Y, axis=0, bc_type="not-a-knot").c
    d = np.zeros_like(c)
    d[1] = 3.0 * c[0]
    d[2] = 2.0 * c[1]
    d[3] = c[2]
    coeffs = np.ascontiguousarray(np.concatenate([c, d], axis=2))
    assert coeffs.shape[2] == N_RAIL_COLUMNS
    return float(s[0]), float(dx), coeffs


def check_coverage(irregularities: Irregularities, s_min: float, s_max: float) -> None:
    """Raise :class:`~raildyn.errors.InputError` unless the irregularities cover the distances
    [s_min, s_max] [m] that the running gears pass over (outside their grid the kernel's
    spline would be extrapolated, which is not an irregularity anyone measured)."""
    s = irregularities.distance
    tol = 1e-9 * max(1.0, abs(s_max))
    if s[0] > s_min + tol or s[-1] < s_max - tol:
        raise InputError("irregularities.distance", f"covers {s[0]:g} … {s[-1]:g} m; the "
                         f"running gears pass over {s_min:g} … {s_max:g} m in this run "
                         "(give irregularities over the whole range, or a shorter t_end)")


def rail_positions(irregularities: Irregularities, s) -> np.ndarray:
    """y_L, y_R, z_L, z_R [m] at distances ``s`` (any shape; last axis added, length 4), from
    the same spline as the kernel's."""
    from scipy.interpolate import PPoly
    x0, dx, coeffs = rail_spline(irregularities)
    breaks = x0 + dx * np.arange(coeffs.shape[1] + 1)
    return PPoly(coeffs[:, :, :4], breaks, extrapolate=False)(np.asarray(s, float))


def add_rail_positions(ds, system, run: dict):
    """``ds`` with ``rail_position`` (time, rodal, rail_channel) [m]: the rails under each
    running gear at its own distance (nothing added on a perfect track)."""
    irr = system.irregularities
    if irr is None:
        return ds
    s = system.s0[None, :] + system.speed * np.asarray(run["t"], float)[:, None]
    ds = ds.assign_coords(rail_channel=("rail_channel", list(RAIL_CHANNELS)))
    ds["rail_position"] = (("time", "rodal", "rail_channel"), rail_positions(irr, s), {
        "units": "m", "long_name": "rail positions under the running gear (lateral + left, "
        "vertical + up) from the track irregularities"})
    ds.attrs["irregularities"] = irr.source or "given"
    return ds



def faded(irregularities: Irregularities, start: float, length: float) -> Irregularities:
    """The irregularities multiplied by a fade-in window: 0 before ``start`` [m], rising over
    ``length`` [m] by the quintic smoothstep 10ξ³ − 15ξ⁴ + 6ξ⁵ (C², so that the rails'
    accelerations stay continuous), 1 after. ``length`` 0: a step at ``start``.

    :func:`raildyn.simulation.simulate` fades them in ahead of the leading coupling's
    starting position, so that the train starts from its static equilibrium on the perfect
    track (under the standing train the irregularities are zero) without a start transient.
    """
    s = irregularities.distance
    if length > 0.0:
        xi = np.clip((s - start) / length, 0.0, 1.0)
        win = xi ** 3 * (10.0 - 15.0 * xi + 6.0 * xi * xi)
    else:
        win = (s >= start).astype(float)
    return Irregularities(s, irregularities.alignment * win, irregularities.level * win,
                          irregularities.cross_level * win, irregularities.gauge * win,
                          (irregularities.source + f", faded in over {length:g} m from "
                           f"{start:g} m").lstrip(", "))


def faded_for(train, irregularities, fade_in: float):
    """``irregularities`` checked and :func:`faded` in over ``fade_in`` [m] ahead of the
    leading coupling of ``train`` at t = 0 (rear coupling at s = 0); None stays None."""
    from ..track.kinematics import coupling_offsets
    if irregularities is None:
        return None
    front = float(coupling_offsets([car.length for car in train.cars])[-1])
    return faded_from(irregularities, front, fade_in)


def faded_from(irregularities, front: float, fade_in: float):
    """``irregularities`` checked and :func:`faded` in over ``fade_in`` [m] from ``front``
    [m] (the leading running gear at t = 0); None stays None."""
    import math
    if irregularities is None:
        return None
    if not isinstance(irregularities, Irregularities):
        raise InputError("irregularities", f"got {type(irregularities).__name__}; expected "
                         "raildyn.track.irregularities.Irregularities or None")
    if isinstance(fade_in, bool) or not isinstance(fade_in, (int, float)) or not (
            math.isfinite(fade_in) and fade_in >= 0):
        raise InputError("irregularity_fade_in", f"got {fade_in!r}; expected a distance "
                         ">= 0 m")
    return faded(irregularities, float(front), float(fade_in))
