"""A conventional car on two two-axle bogies as a topology (``docs/vehicles.md``).

Bodies: the carbody (y, z, roll, pitch, yaw), two bogie frames (the same five), four
wheelsets (y, z, roll, yaw; no pitch: the spin is not a degree of freedom, the wheels roll at
V/r0). Each wheelset's vertical and roll are eliminated by the linearised rigid contact as the
Talgo rodal's (Joly, eq. 3.4: z = z_v, θ = κ (y − y_a + r0 θc) + θc); its lateral y and yaw
are independent coordinates. Solid wheelsets carry the longitudinal creep force (f11),
independent wheels do not (f11 = 0).

Elements: per axlebox a primary ``spring_damper`` (x, y, z) at ±s_p; per bogie the secondary
of :func:`raildyn.model.builders.parts.secondary_connections` (springs per side, lateral and
yaw dampers, anti-roll bar, bump stop); one ``wheel_rail_contact`` per wheelset.

Independent coordinates (:mod:`.parts`): each body's own remaining dofs, ``"car1.y"`` …,
``"bogie1.yaw"``, ``"wheelset3.y"``, ordered by position along the train (the mass and
stiffness matrices stay banded).
"""

from __future__ import annotations

from ...spec.vehicles import bogie_car_layout
from .parts import BodyDraft, Part, bogie_part, own_coordinates, secondary_connections

__all__ = ["bogie_car_part"]


def bogie_car_part(veh, *, car_name: str, first_bogie: int, first_station: int,
                   n_stations: int, geometry, contact) -> Part:
    """The topology part of a car on two bogies (``spec.vehicles.BogieCar``).

    Parameters
    ----------
    veh : raildyn.spec.vehicles.BogieCar
        The car; ``veh.x0`` [m] its rear coupling point in the consist.
    car_name : str
        Its carbody's body name (``"car 1"``, ``"power car 2"``).
    first_bogie : int
        Number of its rear bogie (bogies and wheelsets are numbered along the consist from 1;
        wheelset numbers follow the stations).
    first_station, n_stations : int
        Station (running gear) index of its rear wheelset; stations in the whole consist.
    geometry : raildyn.contact.linear.JolyGeometry
    contact : raildyn.spec.train.LinearContact
    """
    cb = veh.carbody
    mid = veh.x0 + 0.5 * veh.length
    car = BodyDraft(car_name, "car", cb.mass, (cb.roll_inertia, cb.pitch_inertia,
                                                  cb.yaw_inertia), mid, cb.cg_height,
                    floor_height=cb.floor_height)
    part = Part()
    lay = bogie_car_layout(veh)
    bogie_parts = []
    for i, xb in enumerate(lay["bogies"]):
        st = first_station + 2 * i
        frame, bp = bogie_part(f"bogie {first_bogie + i}", veh.bogie, mid + xb,
                               2 * (first_bogie + i) - 1, st,
                               n_stations, geometry, contact)
        bp.connections += secondary_connections(car, frame, veh.secondary, st)
        bogie_parts.append(bp)
    rear, front = bogie_parts
    part.bodies = rear.bodies + [car] + front.bodies
    part.coords = rear.coords + own_coordinates(car) + front.coords
    part.constraints = rear.constraints + front.constraints
    part.connections = rear.connections + front.connections
    part.rear = (car, car.marker("rear coupling", veh.x0, 0.0, veh.coupler_height))
    part.front = (car, car.marker("front coupling", veh.x0 + veh.length, 0.0,
                                  veh.coupler_height))
    return part
