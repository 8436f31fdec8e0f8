"""Hydraulic dampers with their mounts in series (Maxwell elements) and their compiled law
``series_damper``.

Law ``series_damper``: a spring K in series with a damper (thesis §5.4.2), one internal state
s, the damper's stroke in the element's local unit: the local force f = K (d − s); the damper
carries F = f / a (a = 1 for a damper along an axis, 2 d for the pair of dampers at ±d on a
relative rotation, whose moment is 2 d F) and strokes at v(F), the inverse of its
force–velocity curve; the local stroke rate is ṡ = v(F) / b (b = 1, or d: a rotation s is
the stroke over d). The curve is either

* a piecewise-linear table (v_i, F_i) from (0, 0), odd-symmetric and continued with its last
  slope (:func:`raildyn.model.laws.damper_curve_velocity`, the Talgo kernel's reading of
  ``intercar_types.*.longitudinal_dampers``; its forces must increase strictly, as the
  stroke is integrated from the force), or
* slope c up to the blow-off force F_b and c_b beyond (:func:`blow_off_velocity`; F_b = 0:
  v = F / c).

Linear limit (the linear model's Maxwell element ``series_stiffness``, ``series_damping``):
f = K (d − s), c_local ṡ = f with c_local = a b c, c the curve's slope at 0.
"""

from __future__ import annotations

import numba
import numpy as np

from ...errors import InputError
from ...spec.schema import Field
from ..elements import Element
from ..laws import check_damper_curve, damper_curve_slope, damper_curve_velocity
from ..topology import Connection
from .base import (
    AXES,
    NONNEGATIVE,
    POSITIVE,
    ROTATIONS,
    BuildContext,
    law,
    register,
    relative,
    relative_rotation,
)

__all__ = ["blow_off_velocity", "series_damper_law"]

_HEAD = 7
"""Parameters before the curve's points: K, c, F_b, c_b, a, b, n."""


@numba.njit(cache=True, inline="always")
def blow_off_velocity(force, c, f_b, c_b):
    """Stroke velocity [m/s] of a damper carrying ``force`` [N]: slope c [N·s/m] up to the
    blow-off force f_b [N], slope c_b beyond (odd in the force); f_b = 0: no blow-off
    (the inverse of the two-segment force–velocity curve)."""
    a = abs(force)
    if f_b <= 0.0 or a <= f_b or c_b <= 0.0:
        v = a / c
    else:
        v = f_b / c + (a - f_b) / c_b
    return v if force >= 0.0 else -v


def _energy(d, par, p0, s, s0):
    return 0.5 * par[p0] * (d[0] - s[s0]) ** 2


@law("series_damper", states=1, energy=_energy,
     parameters="K [N/m or N·m/rad], c [N·s/m], F_b [N], c_b [N·s/m], a [-, or m], b [-, or "
                "m], n, then the curve's n velocities [m/s] and n forces [N] (n = 0: no curve)",
     doc="f = K (d − s), ṡ = v(f / a) / b with v the inverse force–velocity curve (table or "
         "blow-off; thesis §5.4.2)")
@numba.njit(cache=True, inline="always")
def series_damper_law(d, dd, m, par, p0, s, s0, f, sdot):
    """Local force ``f[0]`` [N or N·m] and stroke rate ``sdot[s0]`` of a damper in series with
    its mounts (module docstring)."""
    F = par[p0] * (d[0] - s[s0])
    f[0] = F
    n = int(par[p0 + 6])
    if n > 0:
        a = p0 + _HEAD
        v = damper_curve_velocity(F / par[p0 + 4], par[a:a + n], par[a + n:a + 2 * n])
        sdot[s0] = v / par[p0 + 5]
    else:
        sdot[s0] = blow_off_velocity(F, par[p0 + 1], par[p0 + 2], par[p0 + 3])


def _curve(c: Connection) -> tuple[np.ndarray, np.ndarray] | None:
    """The connection's force–velocity table, checked, or None (its linear slope only)."""
    p = c.params
    path = c.path or c.name
    v, f = p.get("velocities", ()), p.get("forces", ())
    if not v and not f:
        return None
    if not v or not f:
        raise InputError(f"{path}.{'velocities' if not v else 'forces'}", "a force–velocity "
                         "curve needs both velocities and forces")
    if p.get("blow_off_force", 0.0) > 0.0:
        raise InputError(f"{path}.blow_off_force", "give either a blow-off or a "
                         "force–velocity curve, not both")
    v, f = check_damper_curve(v, f, path)
    if np.any(np.diff(f) <= 0.0):
        raise InputError(f"{path}.forces", "the nonlinear simulation integrates the damper "
                         "stroke from its force, so the curve's forces must increase strictly")
    slope = damper_curve_slope(v, f)
    if abs(slope - p["damping"]) > 1e-9 * slope:
        raise InputError(f"{path}.damping", f"got {p['damping']:g} N*s/m; the curve's slope at "
                         f"0 is {slope:g} N*s/m: give damping as that slope (the linear model's)")
    return v, f


def _with_curve(head: list[float], curve) -> np.ndarray:
    if curve is None:
        return np.array(head + [0.0])
    v, f = curve
    return np.concatenate([head, [float(v.size)], v, f])


_CURVE_FIELDS = {
    "velocities": Field("floats", "m/s", "force–velocity curve of one damper: velocities, "
                        "from 0, increasing (empty: the linear slope `damping` only)",
                        minimum=0.0, default=()),
    "forces": Field("floats", "N", "the curve's forces, from 0, increasing strictly",
                    minimum=0.0, default=()),
}


def _series_parameters(e, params: dict) -> np.ndarray:
    return _with_curve([params["series_stiffness"], params["damping"],
                        params.get("blow_off_force", 0.0), params.get("blow_off_damping", 0.0),
                        1.0, 1.0], _curve_of(e, params))


def _curve_of(e, params):
    v, f = params.get("velocities", ()), params.get("forces", ())
    return (np.asarray(v, float), np.asarray(f, float)) if v else None


@register("series_damper",
          "hydraulic damper with its mounts: a spring k_s in series with a damper of linear "
          "slope c (its force–velocity curve or blow-off in the nonlinear model), along one "
          "track axis between two markers — yaw dampers (x), lateral dampers (y); one internal "
          "state, the damper's stroke (Maxwell element, thesis §5.4.2)",
          {"axis": Field("choice", "", "track axis of the damper", choices=AXES),
           "series_stiffness": Field("float", "N/m", "k_s of the damper and its mounts",
                                     **POSITIVE),
           "damping": Field("float", "N*s/m", "c: slope of the force–velocity curve at 0",
                            **POSITIVE),
           "blow_off_force": Field("float", "N", "force above which the relief valve opens "
                                   "(0: no blow-off; nonlinear model)", **NONNEGATIVE),
           "blow_off_damping": Field("float", "N*s/m", "slope beyond the blow-off",
                                     **NONNEGATIVE),
           **_CURVE_FIELDS},
          law="series_damper", parameters=_series_parameters)
def _series_damper(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = relative(c, ctx.reduction)
    i = AXES.index(c.params["axis"])
    if E is not None and np.any(E[i] != 0.0):
        raise InputError(c.path or c.name, "a series damper to the track is not supported "
                         "(its stroke would need the track input's rate)")
    _curve(c)
    return [Element(name=c.name, kind="suspension", J=J[[i]], local=(f"d{AXES[i]}",),
                    local_units=("m",),
                    series_stiffness=np.array([c.params["series_stiffness"]]),
                    series_damping=np.array([c.params["damping"]]),
                    index=c.station or 0)]


def _rotational_parameters(e, params: dict) -> np.ndarray:
    curve = _curve_of(e, params)
    if curve is None:       # the torsional Maxwell element itself: K = 2 k_s d², c = 2 c d²
        return _with_curve([e.series_stiffness[0], e.series_damping[0], 0.0, 0.0, 1.0, 1.0],
                           None)
    d = params["lever_arm"]
    return _with_curve([e.series_stiffness[0], params["damping"], 0.0, 0.0, 2.0 * d, d],
                       curve)


@register("rotational_series_damper",
          "a pair of dampers at ±d acting on a relative rotation (rigid-front inter-car "
          "dampers): torsional series stiffness 2 k_s d², damping 2 c d² (each damper's "
          "force–velocity curve in the nonlinear model); one internal state, the relative "
          "rotation taken by the dampers' strokes (stroke / d)",
          {"rotation": Field("choice", "", "relative rotation it acts on",
                             choices=ROTATIONS),
           "series_stiffness": Field("float", "N/m", "k_s of one damper and its mounts",
                                     **POSITIVE),
           "damping": Field("float", "N*s/m", "c: linear slope of one damper", **POSITIVE),
           "lever_arm": Field("float", "m", "d: the dampers' offset from the joint", **POSITIVE),
           **_CURVE_FIELDS},
          law="series_damper", parameters=_rotational_parameters)
def _rotational_series_damper(c: Connection, ctx: BuildContext) -> list[Element]:
    J, _ = relative_rotation(c, ctx.reduction)
    p = c.params
    _curve(c)
    i = ROTATIONS.index(p["rotation"])
    d2 = 2.0 * p["lever_arm"] ** 2
    return [Element(name=c.name, kind="intercar", J=J[[i]], local=(f"relative {p['rotation']}",),
                    local_units=("rad",), series_stiffness=np.array([d2 * p["series_stiffness"]]),
                    series_damping=np.array([d2 * p["damping"]]), index=c.station or 0)]
