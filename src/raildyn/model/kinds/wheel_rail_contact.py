"""The wheel–rail contact of a wheelset or single-axle running gear: its linear element (Kalker's
creep forces, the gravitational stiffness of the rigid contact); in the topology kernel it is
the kernel's own contact code (law ``wheel_rail_contact``, no compiled law here)."""

from __future__ import annotations

from ...contact.linear import kalker_linear_wheelset
from ..elements import Element
from ..topology import Connection
from ..track_inputs import contact_inputs, track_rows
from .base import BuildContext, register


@register("wheel_rail_contact",
          "wheel–rail contact of a wheelset or single-axle running gear: Kalker's linear creep "
          "forces and the gravitational stiffness of the rigid contact on Joly's geometry "
          "(thesis eq. 3.4–3.6, 5.31); tabulated geometry and a creep law in the nonlinear model",
          {},
          law="wheel_rail_contact")
def _contact(c: Connection, ctx: BuildContext) -> list[Element]:
    red = ctx.reduction
    j = c.station
    con, geo = ctx.contact, ctx.geometry
    Jq, _ = red.rows(c.body_a, ("y", "yaw"))
    load = float(ctx.loads[j])
    solid = ctx.solid[j]
    K, DV = kalker_linear_wheelset(geo, con.e0, con.r0, con.gamma0, con.f11 if solid else 0.0,
                                   con.f22, con.f23, con.f33, load)
    rows = track_rows(j, red.topology.n_stations, geo, con.e0, con.r0)
    return [Element(name=c.name, kind="contact", J=Jq, local=("u", "psi"),
                    local_units=("m", "rad"), stiffness=K, damping_over_speed=DV, index=j,
                    **contact_inputs(rows, load))]
