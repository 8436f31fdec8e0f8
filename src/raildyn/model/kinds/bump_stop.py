"""The bump stop and its compiled law ``bump_stop``.

Law ``bump_stop``: f = k (|d| − g) sign d for |d| > g, else 0 (clearance g ≥ 0; g = 0 is the
linear spring k, the linear element's).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...spec.schema import Field
from ..elements import Element
from ..topology import Connection
from .base import AXES, POSITIVE, BuildContext, element, law, register, relative


def _energy(d, par, p0, s, s0):
    return 0.5 * par[p0] * max(abs(d[0]) - par[p0 + 1], 0.0) ** 2


@law("bump_stop", states=0, energy=_energy, parameters="k [N/m], clearance g [m]",
     doc="f = k (|d| − g) sign d for |d| > g, else 0")
@numba.njit(cache=True, inline="always")
def bump_stop_law(d, dd, m, par, p0, s, s0, f, sdot):
    """Force [N] of a bump stop of stiffness ``par[p0]`` and clearance ``par[p0 + 1]``."""
    k = par[p0]
    g = par[p0 + 1]
    a = abs(d[0]) - g
    f[0] = 0.0 if a <= 0.0 else math.copysign(k * a, d[0])


def _parameters(e, params: dict) -> np.ndarray:
    return np.array([params["stiffness"], params["clearance"]])


def _rows(c: Connection, ctx: BuildContext) -> list[Element]:
    """The stop's element, its stiffness at rest k when the clearance is 0, else 0 (free)."""
    J, E = relative(c, ctx.reduction)
    i = AXES.index(c.params["axis"])
    k = c.params["stiffness"] if c.params["clearance"] == 0.0 else 0.0
    return [element(c, J[[i]], E[[i]], [f"d{AXES[i]}"], ["m"], np.array([[k]]), None,
                    kind="suspension")]


@register("bump_stop",
          "lateral bump stop: no force inside the clearance, k (|d| − clearance) beyond it "
          "(the linear model sees k only when the clearance is 0)",
          {"axis": Field("choice", "", "track axis", choices=AXES, default="y"),
           "clearance": Field("float", "m", "free travel each side before contact",
                              minimum=0.0, maximum=0.2),
           "stiffness": Field("float", "N/m", "stiffness once in contact", **POSITIVE)},
          law="bump_stop", parameters=_parameters, kernel_build=_rows)
def _bump_stop(c: Connection, ctx: BuildContext) -> list[Element]:
    if c.params["clearance"] > 0.0:
        return []     # no force about the centred position: nothing in the linear model
    return _rows(c, ctx)
