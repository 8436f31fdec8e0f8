"""A body held by lateral and yaw spring–dampers to the track or to a fixed frame (law
``linear``)."""

from __future__ import annotations

import numpy as np

from ...spec.schema import Field
from ..elements import Element
from ..topology import Connection
from .base import NONNEGATIVE, BuildContext, register

_RESTRAINT_FIELDS = {
    "lateral_stiffness": Field("float", "N/m", "lateral stiffness", **NONNEGATIVE),
    "lateral_damping": Field("float", "N*s/m", "lateral damping", **NONNEGATIVE),
    "yaw_stiffness": Field("float", "N*m/rad", "yaw stiffness", **NONNEGATIVE),
    "yaw_damping": Field("float", "N*m*s/rad", "yaw damping", **NONNEGATIVE)}


def _restraint(c: Connection, ctx: BuildContext, kind: str, local: tuple[str, str],
               track: bool) -> list[Element]:
    """A body's lateral displacement at a marker and its yaw held by spring–dampers to the
    track (its anchor follows the alignment under the station, its yaw damper acts on the
    absolute yaw rate, docs/linear_response.md) or to a fixed frame."""
    red = ctx.reduction
    Ja, _ = red.marker_rows(c.body_a, c.marker_a)
    Jr, _ = red.rotation_rows(c.body_a)
    p = c.params
    inputs = {}
    if track:
        a_row = np.zeros(red.topology.n_inputs)
        a_row[3 * c.station] = 1.0
        zero = np.zeros_like(a_row)
        inputs = dict(E=np.array([-a_row, zero]), E_slope=np.array([zero, -a_row]),
                      E_rate=np.array([-a_row, zero]))
    return [Element(name=c.name, kind=kind, J=np.array([Ja[1], Jr[2]]), local=local,
                    local_units=("m", "rad"),
                    stiffness=np.diag([p["lateral_stiffness"], p["yaw_stiffness"]]),
                    damping=np.diag([p["lateral_damping"], p["yaw_damping"]]),
                    index=c.station or 0, **inputs)]


@register("track_restraint",
          "a vehicle end held to the track by a lateral and a yaw spring–damper (the stand-in "
          "of a coupled vehicle, thesis §5.2.2); anchored to the alignment under its station",
          _RESTRAINT_FIELDS, law="linear")
def _track_restraint(c: Connection, ctx: BuildContext) -> list[Element]:
    return _restraint(c, ctx, "end", ("lateral", "yaw"), track=True)


@register("frame_restraint",
          "a body held to a fixed frame (a test rig's) by a lateral and a yaw spring–damper; "
          "the frame does not follow the track's irregularities",
          _RESTRAINT_FIELDS, law="linear")
def _frame_restraint(c: Connection, ctx: BuildContext) -> list[Element]:
    return _restraint(c, ctx, "rig", ("u", "psi"), track=False)
