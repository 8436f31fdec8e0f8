"""Linear spring–damper kinds and their compiled law ``linear``.

Law ``linear``: f_i = k_i d_i + c_i ḋ_i on each local coordinate (diagonal local matrices),
the linear element itself; its Jacobian at rest is the kind's stiffness and damping.
"""

from __future__ import annotations

import numba
import numpy as np

from ...spec.schema import Field
from ..elements import Element
from ..topology import Connection
from .base import (
    AXES,
    NONNEGATIVE,
    POSITIVE,
    ROTATIONS,
    BuildContext,
    element,
    law,
    register,
    relative,
    relative_rotation,
)


def _energy(d, par, p0, s, s0):
    return sum(0.5 * par[p0 + 2 * i] * d[i] ** 2 for i in range(len(d)))


@law("linear", states=0, energy=_energy,
     parameters="k_1, c_1, k_2, c_2, … per local coordinate [N/m or N·m/rad, N·s/m or "
                "N·m·s/rad]",
     doc="f_i = k_i d_i + c_i ḋ_i (diagonal local stiffness and damping)")
@numba.njit(cache=True, inline="always")
def linear_law(d, dd, m, par, p0, s, s0, f, sdot):
    """f_i = k_i d_i + c_i ḋ_i [N or N·m] for i < m; parameters k_i, c_i from ``par[p0]``."""
    for i in range(m):
        f[i] = par[p0 + 2 * i] * d[i] + par[p0 + 2 * i + 1] * dd[i]


@register("spring_damper",
          "linear spring and viscous damper between two markers along up to three track axes "
          "(force −k d − c ḋ on body a, d = r_a − r_b)",
          {**{f"k{a}": Field("float", "N/m", f"stiffness along {a}", **NONNEGATIVE)
              for a in AXES},
           **{f"c{a}": Field("float", "N*s/m", f"viscous damping along {a}", **NONNEGATIVE)
              for a in AXES}},
          law="linear")
def _spring_damper(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = relative(c, ctx.reduction)
    p = c.params
    keep = [i for i, a in enumerate(AXES) if p[f"k{a}"] > 0 or p[f"c{a}"] > 0]
    if not keep:
        return []
    return [element(c, J[keep], E[keep], [f"d{AXES[i]}" for i in keep], ["m"] * len(keep),
                    np.diag([p[f"k{AXES[i]}"] for i in keep]),
                    np.diag([p[f"c{AXES[i]}"] for i in keep]),
                    kind="suspension")]


@register("coupler",
          "coupler between two vehicles' ends: a linear spring and damper along the three "
          "track axes between the two coupling points (a spring_damper by another name)",
          {**{f"k{a}": Field("float", "N/m", f"stiffness along {a}", **NONNEGATIVE)
              for a in AXES},
           **{f"c{a}": Field("float", "N*s/m", f"viscous damping along {a}", **NONNEGATIVE)
              for a in AXES}},
          law="linear")
def _coupler(c: Connection, ctx: BuildContext) -> list[Element]:
    return [Element(**{**e.__dict__, "kind": "coupler"}) for e in _spring_damper(c, ctx)]


@register("rotational_spring_damper",
          "linear torsional springs and dampers on the relative rotations of two bodies "
          "(roll, pitch, yaw; moment −k Δθ − c Δθ̇ on body a) — inter-car joints, bushings",
          {**{f"k_{r}": Field("float", "N*m/rad", f"stiffness on relative {r}", **NONNEGATIVE)
              for r in ROTATIONS},
           **{f"c_{r}": Field("float", "N*m*s/rad", f"damping on relative {r}", **NONNEGATIVE)
              for r in ROTATIONS}},
          law="linear")
def _rotational(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = relative_rotation(c, ctx.reduction)
    p = c.params
    order = (2, 0, 1)    # yaw, roll, pitch: the inter-car joint's order (eq. 5.20)
    return [element(c, J[list(order)], E[list(order)],
                    [f"relative {ROTATIONS[i]}" for i in order], ["rad"] * 3,
                    np.diag([p[f"k_{ROTATIONS[i]}"] for i in order]),
                    np.diag([p[f"c_{ROTATIONS[i]}"] for i in order]), kind="intercar")]


@register("anti_roll_bar",
          "anti-roll (torsion) bar: a torsional stiffness on the relative roll of two bodies "
          "[N·m/rad] (moment −k Δφ on body a)",
          {"k_roll": Field("float", "N*m/rad", "torsional stiffness on relative roll",
                           **POSITIVE)},
          law="linear")
def _anti_roll_bar(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = relative_rotation(c, ctx.reduction)
    return [element(c, J[[0]], E[[0]], ["relative roll"], ["rad"],
                    np.array([[c.params["k_roll"]]]), None, kind="suspension")]
