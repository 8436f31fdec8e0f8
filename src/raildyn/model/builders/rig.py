"""The wheelset rig as a topology: one wheelset (or single-axle running gear) on the rails,
held to a fixed frame by a lateral and a yaw spring–damper (the classical validation case,
thesis §3.5). Independent coordinates q = [u, ψ]; its roll and vertical come from the
linearised rigid contact, as a running gear's in a train (:mod:`.talgo`)."""

from __future__ import annotations

from ...contact.linear import joly_geometry
from ...spec.train import Rig
from ..linear_model import Model
from ..topology import Body, Connection, Constraint, Coordinate, Marker, Topology
from ..track_inputs import track_rows
from . import model_from_topology

__all__ = ["rig_topology", "assemble_rig"]


def rig_topology(rig: Rig) -> Topology:
    c = rig.contact
    geo = joly_geometry(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    ws = Body("wheelset", "wheelset", rig.mass, (rig.roll_inertia, 0.0, rig.yaw_inertia),
              dofs=("y", "z", "roll", "yaw"), markers=(Marker("centre"),), station=0,
              spin_inertia=rig.spin_inertia, wheel_radius=c.r0,
              local_names=("u", "w", "theta", "pitch", "psi"),
              categories=("wheelset lateral", "wheelset bounce", "wheelset lateral",
                          "wheelset pitch", "wheelset yaw"))
    rows = track_rows(0, 1, geo, c.e0, c.r0)
    constraints = (
        Constraint("contact vertical", ((("wheelset", "z"), 1.0),), rows["level"], "contact"),
        Constraint("contact roll", ((("wheelset", "roll"), 1.0),
                                    (("wheelset", "y"), -geo.roll_slope)),
                   rows["theta"], "contact"))
    coords = (Coordinate("u", ((("wheelset", "y"), 1.0),)),
              Coordinate("psi", ((("wheelset", "yaw"), 1.0),), "rad"))
    conns = (Connection("wheel-rail contact", "wheel_rail_contact", "wheelset", "", "track",
                        station=0),
             Connection("rig springs", "frame_restraint", "wheelset", "centre", "frame",
                        station=0, params=dict(
                            lateral_stiffness=rig.lateral_stiffness,
                            lateral_damping=rig.lateral_damping,
                            yaw_stiffness=rig.yaw_stiffness, yaw_damping=rig.yaw_damping)))
    return Topology((ws,), conns, constraints, coords, 1)


def assemble_rig(rig: Rig) -> Model:
    """The linear model of the rig from its topology (its wheels carry ``rig.axle_load``)."""
    c = rig.contact
    geo = joly_geometry(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    return model_from_topology(rig, rig_topology(rig), contact=c, geometry=geo,
                               solid=(rig.wheels == "solid",), gravity=None,
                               loads=(rig.axle_load,), is_rig=True)
