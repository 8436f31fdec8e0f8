"""A Jakobs-bogie set as a topology (``docs/vehicles.md``).

N carbodies on N + 1 two-axle bogies. Consecutive carbodies share a spherical articulation
E_j above the centre of the bogie between them (lateral and vertical of the shared point, as
the Talgo articulation, thesis §5.2); the end bogies carry one carbody each. The secondary
suspension (:func:`raildyn.model.builders.parts.secondary_connections`) joins each bogie to the
carbodies it carries: at an end bogie the whole secondary acts on its one carbody, at a shared
bogie each of the two carbodies takes half of every element (a symmetric stand-in for the
articulation ring that one carbody carries and the other rests on: the same forces on the
shared point, the roll and yaw reactions split between the two cars). Inter-car elements
(``rotational_spring_damper``) act on the relative rotations of consecutive carbodies.

Independent coordinates: natural coordinates for the carbody chain as the Talgo builder's —
every articulation point's lateral and vertical displacement (``"art<j>.y"``, ``"art<j>.z"``,
the end points E_1 and E_{N+1} above the end bogies included) and every carbody's roll
(``"car<k>.roll"``) — and each bogie's and wheelset's own (:mod:`.bogie`), ordered by position.
"""

from __future__ import annotations

from ...spec.vehicles import jakobs_layout
from ..topology import Connection, Constraint, Coordinate
from .parts import BodyDraft, Part, bogie_part, coordinate_name, secondary_connections

__all__ = ["jakobs_part", "point_terms_draft"]


def point_terms_draft(b: BodyDraft, marker: str, axis: str):
    """Displacement of a marker along ``axis`` ("y" or "z") as terms over the body's dofs
    (d_y = y + ψ p_x − φ p_z, d_z = z + φ p_y − χ p_x; ``model.topology``)."""
    m = b.markers[marker]
    coefs = ({"y": 1.0, "yaw": m.x, "roll": -m.z} if axis == "y"
             else {"z": 1.0, "roll": m.y, "pitch": -m.x})
    return tuple(((b.name, d), c) for d, c in coefs.items() if c != 0.0)


def jakobs_part(veh, *, first_car: int, first_bogie: int, first_articulation: int,
                first_station: int, n_stations: int, geometry, contact) -> Part:
    """The topology part of a Jakobs set (``spec.vehicles.JakobsSet``).

    Carbodies ``"car <first_car>"`` …, bogies ``"bogie <first_bogie>"`` …, articulations
    numbered from ``first_articulation``; ``first_station`` the station of its rear wheelset
    of ``n_stations`` in the consist."""
    xa = [veh.x0 + x for x in jakobs_layout(veh)["articulations"]]
    n = len(veh.carbodies)
    part = Part()
    cars = []
    for k, cb in enumerate(veh.carbodies):
        car = BodyDraft(f"car {first_car + k}", "car", cb.mass,
                        (cb.roll_inertia, cb.pitch_inertia, cb.yaw_inertia),
                        0.5 * (xa[k] + xa[k + 1]), cb.cg_height,
                        floor_height=cb.floor_height)
        car.marker("rear", xa[k], 0.0, veh.articulation_height)
        car.marker("front", xa[k + 1], 0.0, veh.articulation_height)
        cars.append(car)
    for j in range(1, n):
        for axis in ("y", "z"):
            terms = point_terms_draft(cars[j - 1], "front", axis) + tuple(
                (key, -v) for key, v in point_terms_draft(cars[j], "rear", axis))
            part.constraints.append(Constraint(
                f"articulation {first_articulation + j} {axis}", terms, kind="joint",
                joint=(cars[j - 1].name, "front", cars[j].name, "rear")))
        part.connections.append(Connection(
            f"inter-car {first_articulation + j}", "rotational_spring_damper", cars[j].name,
            "rear", cars[j - 1].name, "front", params=dict(veh.intercar),
            station=first_station + 2 * j))
    for j in range(n + 1):
        st = first_station + 2 * j
        frame, bp = bogie_part(f"bogie {first_bogie + j}", veh.bogies[j], xa[j],
                               2 * (first_bogie + j) - 1, st, n_stations, geometry, contact)
        carried = [cars[k] for k in (j - 1, j) if 0 <= k < n]
        for car in carried:
            tag = "" if len(carried) == 1 else f" {car.name}"
            bp.connections += secondary_connections(car, frame, veh.secondary, st,
                                                    scale=1.0 / len(carried), tag=tag)
        part.bodies += bp.bodies
        part.constraints += bp.constraints
        part.connections += bp.connections
        part.coords += bp.coords
        car, m = (cars[j], "rear") if j < n else (cars[n - 1], "front")
        a = first_articulation + j
        for axis in ("y", "z"):
            part.coords.append((xa[j], Coordinate(f"art{a}.{axis}",
                                                  point_terms_draft(car, m, axis))))
    for car in cars:
        part.coords.append((car.x, Coordinate(coordinate_name(car.name, "roll"),
                                              (((car.name, "roll"), 1.0),), "rad")))
    part.bodies += cars
    part.rear = (cars[0], cars[0].marker("rear coupling", veh.x0, 0.0, veh.coupler_height))
    part.front = (cars[-1], cars[-1].marker("front coupling", veh.x0 + veh.length, 0.0,
                                            veh.coupler_height))
    return part
