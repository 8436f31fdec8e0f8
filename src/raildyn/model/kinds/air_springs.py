"""Air springs: the linear pair (law ``linear``) and the vertical Nishimura pair with its
compiled law ``nishimura_air_springs`` (thesis §5.4.2, fig. 5.18).

Law ``nishimura_air_springs``: two Nishimura air springs at ±c about the markers, on the
local (vertical d_z, roll Δφ): spring deflections x_± = d_z ± c Δφ, each spring's force F_±
and internal rate from :func:`raildyn.model.laws.nishimura_air_spring` (internal states: the
deflections x_r of the k3 ∥ c branches of the + and − spring, the Talgo kernel's), local
forces f = (F_+ + F_−, c (F_+ − F_−)). Its linearisation is exact (the law is linear): each
spring is k_p in parallel with a Maxwell element (k_s, c_s)
(:func:`raildyn.model.laws.nishimura_maxwell`), so the pair's linear element has stiffness
diag(2 k_p, 2 c² k_p) and series stiffness and damping (2 k_s, 2 c² k_s), (2 c_s, 2 c² c_s).
"""

from __future__ import annotations

import numba
import numpy as np

from ...spec.schema import Field
from ..elements import Element
from ..laws import nishimura_air_spring, nishimura_maxwell
from ..topology import Connection
from .base import (
    NONNEGATIVE,
    POSITIVE,
    BuildContext,
    element,
    law,
    register,
    relative,
    relative_rotation,
)

_SPACING = Field("float", "m", "c: lateral half-distance of the two springs",
                 minimum=0.1, maximum=2.5)


@register("air_spring_pair",
          "two air springs at ±c about the markers, linear (the Nishimura law is the kind "
          "nishimura_air_springs, on the vertical and roll): lateral and vertical at the "
          "markers, roll 2 c² k_z (thesis §5.4.2)",
          {"lateral_stiffness": Field("float", "N/m", "ky of one air spring", **NONNEGATIVE),
           "lateral_damping": Field("float", "N*s/m", "dy of one air spring", **NONNEGATIVE),
           "vertical_stiffness": Field("float", "N/m", "kz of one air spring", **NONNEGATIVE),
           "vertical_damping": Field("float", "N*s/m", "dz of one air spring", **NONNEGATIVE),
           "semi_spacing": _SPACING},
          law="linear")
def _air_spring_pair(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = relative(c, ctx.reduction)
    Jr, Er = relative_rotation(c, ctx.reduction)
    p = c.params
    two_c2 = 2.0 * p["semi_spacing"] ** 2
    return [element(c, [J[1], J[2], Jr[0]], [E[1], E[2], Er[0]],
                    ("lateral", "vertical", "roll"), ("m", "m", "rad"),
                    np.diag([2 * p["lateral_stiffness"], 2 * p["vertical_stiffness"],
                             two_c2 * p["vertical_stiffness"]]),
                    np.diag([2 * p["lateral_damping"], 2 * p["vertical_damping"],
                             two_c2 * p["vertical_damping"]]), kind="suspension")]


def _energy(d, par, p0, s, s0):
    k1, k2, k3, c = par[p0], par[p0 + 1], par[p0 + 2], par[p0 + 4]
    E = 0.0
    for i, x in enumerate((d[0] + c * d[1], d[0] - c * d[1])):
        xr = s[s0 + i]
        E += 0.5 * (k1 * x * x + k2 * (x - xr) ** 2 + k3 * xr * xr)
    return E


@law("nishimura_air_springs", states=2, energy=_energy,
     parameters="k1, k2, k3 [N/m], c [N·s/m] of one spring, semi-spacing c [m]",
     doc="two Nishimura air springs at ±c on (vertical, roll) (thesis §5.4.2, fig. 5.18)")
@numba.njit(cache=True, inline="always")
def nishimura_air_springs_law(d, dd, m, par, p0, s, s0, f, sdot):
    """Vertical force [N] and roll moment [N·m] of the pair, and the rates [m/s] of its two
    internal deflections (module docstring)."""
    k1 = par[p0]
    k2 = par[p0 + 1]
    k3 = par[p0 + 2]
    cn = par[p0 + 3]
    c = par[p0 + 4]
    FL, sdot[s0] = nishimura_air_spring(d[0] + c * d[1], s[s0], k1, k2, k3, cn)
    FR, sdot[s0 + 1] = nishimura_air_spring(d[0] - c * d[1], s[s0 + 1], k1, k2, k3, cn)
    f[0] = FL + FR
    f[1] = c * (FL - FR)


def _nishimura_parameters(e, params: dict) -> np.ndarray:
    return np.array([params["k1"], params["k2"], params["k3"], params["c"],
                     params["semi_spacing"]])


@register("nishimura_air_springs",
          "two Nishimura air springs at ±c about the markers on the vertical and the roll "
          "(k1 ∥ (k2 in series with k3 ∥ c) each, thesis §5.4.2 fig. 5.18); two internal "
          "states; the lateral of the pair is an air_spring_pair",
          {"k1": Field("float", "N/m", "effective-area stiffness of one spring", **NONNEGATIVE),
           "k2": Field("float", "N/m", "bellows volume stiffness (in series with k3 ∥ c)",
                       **POSITIVE),
           "k3": Field("float", "N/m", "reservoir volume stiffness", **POSITIVE),
           "c": Field("float", "N*s/m", "orifice damping between bellows and reservoir",
                      **POSITIVE),
           "semi_spacing": _SPACING},
          law="nishimura_air_springs", parameters=_nishimura_parameters)
def _nishimura_air_springs(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = relative(c, ctx.reduction)
    Jr, Er = relative_rotation(c, ctx.reduction)
    p = c.params
    kp, ks, cs = nishimura_maxwell(p["k1"], p["k2"], p["k3"], p["c"])
    two_c2 = 2.0 * p["semi_spacing"] ** 2
    return [element(c, [J[2], Jr[0]], [E[2], Er[0]], ("vertical", "roll"), ("m", "rad"),
                    np.diag([2.0 * kp, two_c2 * kp]), None, kind="suspension",
                    series_stiffness=np.array([2.0 * ks, two_c2 * ks]),
                    series_damping=np.array([2.0 * cs, two_c2 * cs]))]
