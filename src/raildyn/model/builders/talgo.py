"""The thesis's articulated set as a topology (thesis §5.2; ``docs/design.md`` §2).

N − 1 carbodies joined by spherical articulations E_2 … E_{N−1}, N single-axle running gears
(rodales) at the articulations E_1 … E_N, each carrying its car's air springs. The independent
coordinates are the natural coordinates of the thesis (``raildyn.model.coordinates``): the
lateral and vertical displacement of every articulation y_j, z_j, every car's roll φ_k and
every rodal's lateral displacement u_j. The constraints eliminated:

* the articulations: consecutive cars share the point E_j (lateral and vertical);
* the guidance (eq. 5.3–5.4): an intermediate rodal's yaw on the bisector of its two cars,
  ψ_j = (β_{j−1} + β_j)/2; an end rodal ψ_1 = (3/2)β_1 − (1/2)β_2 (explicit form,
  ``docs/design.md`` §2);
* the rigid contact, linearised (Joly, eq. 3.4): the rodal's roll θ = κ (u − y_a + r0 θc) + θc
  and vertical w = z_v (the level under it).
"""

from __future__ import annotations

import numpy as np

from ...contact.linear import joly_geometry
from ...spec.train import Train
from ..linear_model import Model
from ..sensors import floor_height
from ..topology import (Body, Connection, Constraint, Coordinate, Marker, Topology,
                        point_terms, spherical_joint)
from ..track_inputs import track_rows
from . import model_from_topology

__all__ = ["talgo_topology", "assemble_talgo"]


def _guidance(n: int, j: int) -> dict[int, float]:
    """Rodal j's yaw as a combination of car yaws {car index: coefficient} (eq. 5.3–5.4)."""
    if j == 0:
        return {0: 1.5, 1: -0.5}
    if j == n - 1:
        return {n - 2: 1.5, n - 3: -0.5} if n >= 3 else {0: 1.0}
    return {j - 1: 0.5, j: 0.5}


def talgo_topology(train: Train, rear_neighbour: str | None = None,
                   front_neighbour: str | None = None) -> Topology:
    """Bodies, markers, constraints, natural coordinates and connections of a Talgo set.

    ``rear_neighbour``/``front_neighbour`` name the body coupled at that end (a power car,
    :mod:`.consist`): the end rodal's guidance is then referred to it as an intermediate
    rodal's, ψ_end = (β_endcar + ψ_neighbour)/2 (the linkage between consecutive bodies),
    instead of the free-end law eq. 5.4; the neighbour's body is not part of this topology
    (the consist adds it)."""
    n = train.n_rodales
    c = train.contact
    geo = joly_geometry(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    keep_roll = train.options.rodal_roll_in_suspension
    cars, rodales = [], []
    for k, car in enumerate(train.cars):
        half, h = 0.5 * car.length, car.cg_height
        markers = [Marker("rear", -half, 0.0, -h), Marker("front", half, 0.0, -h)]
        for j in (k, k + 1):
            if j < n and train.supported_car[j] == k:
                side = "rear" if j == k else "front"
                markers.append(Marker(f"air {side}", -half if j == k else half, 0.0,
                                      train.suspensions[j].height - h))
        cars.append(Body(f"car {k + 1}", "car", car.mass,
                         (car.roll_inertia, car.pitch_inertia, car.yaw_inertia),
                         markers=tuple(markers), x=sum(a.length for a in train.cars[:k]) + half,
                         height=h, floor_height=floor_height(car)))
    x_station = np.concatenate([[0.0], np.cumsum([car.length for car in train.cars])])
    for j, gear in enumerate(train.running_gears):
        rodales.append(Body(
            f"rodal {j + 1}", "rodal", gear.mass, (gear.roll_inertia, 0.0, gear.yaw_inertia),
            dofs=("y", "z", "roll", "yaw"),
            markers=(Marker("air", 0.0, 0.0, train.suspensions[j].height,
                            roll="body" if keep_roll else "track"),),
            station=j, x=float(x_station[j]), spin_inertia=gear.wheel_spin_inertia,
            wheel_radius=c.r0, local_names=("u", "w", "theta", "pitch", "psi"),
            categories=("rodal lateral", "rodal bounce", "rodal lateral", "rodal pitch",
                        "rodal yaw")))

    constraints = []
    for j in range(1, n - 1):        # E_j shared by car j−1 (front) and car j (rear)
        constraints += spherical_joint(f"articulation {j + 1}", cars[j - 1], "front", cars[j],
                                       "rear")
    for j, rod in enumerate(rodales):
        rows = track_rows(j, n, geo, c.e0, c.r0)
        constraints.append(Constraint(f"contact {j + 1} vertical", (((rod.name, "z"), 1.0),),
                                      rows["level"], kind="contact"))
        constraints.append(Constraint(
            f"contact {j + 1} roll", (((rod.name, "roll"), 1.0), ((rod.name, "y"), -geo.roll_slope)),
            rows["theta"], kind="contact"))
        neighbour = rear_neighbour if j == 0 else front_neighbour if j == n - 1 else None
        if neighbour is None:
            guide = tuple(((cars[k].name, "yaw"), -g) for k, g in _guidance(n, j).items())
        else:
            guide = (((cars[0 if j == 0 else n - 2].name, "yaw"), -0.5),
                     ((neighbour, "yaw"), -0.5))
        constraints.append(Constraint(f"guidance {j + 1}", (((rod.name, "yaw"), 1.0),) + guide,
                                      kind="guidance"))

    def at(j):
        return (cars[j], "rear") if j < n - 1 else (cars[n - 2], "front")
    coords = ([Coordinate(f"y{j + 1}", point_terms(*at(j), "y")) for j in range(n)]
              + [Coordinate(f"z{j + 1}", point_terms(*at(j), "z")) for j in range(n)]
              + [Coordinate(f"phi{k + 1}", (((b.name, "roll"), 1.0),), "rad")
                 for k, b in enumerate(cars)]
              + [Coordinate(f"u{j + 1}", (((b.name, "y"), 1.0),)) for j, b in enumerate(rodales)])

    # [nonlinear] air_spring_model = "nishimura": the vertical and roll of each pair are the
    # Nishimura springs (the linear model carries their exact linearisation, internal states
    # included), the lateral stays the pair's linear ky, dy
    nishimura = train.nonlinear.air_spring_model == "nishimura"
    conns = []
    for j in range(n):
        s, k = train.suspensions[j], train.supported_car[j]
        conns.append(Connection(f"contact {j + 1}", "wheel_rail_contact", rodales[j].name, "",
                                "track", station=j))
        side = "rear" if j == k else "front"
        conns.append(Connection(
            f"air springs {j + 1}", "air_spring_pair", cars[k].name, f"air {side}",
            rodales[j].name, "air", station=j,
            params=dict(lateral_stiffness=s.lateral_stiffness, lateral_damping=s.lateral_damping,
                        vertical_stiffness=0.0 if nishimura else s.vertical_stiffness,
                        vertical_damping=0.0 if nishimura else s.vertical_damping,
                        semi_spacing=s.semi_spacing)))
        if nishimura:
            ni = s.nishimura
            conns.append(Connection(
                f"air springs {j + 1} nishimura", "nishimura_air_springs", cars[k].name,
                f"air {side}", rodales[j].name, "air", station=j,
                params=dict(k1=ni.k1, k2=ni.k2, k3=ni.k3, c=ni.c, semi_spacing=s.semi_spacing)))
    ic, ld = train.intercar, train.intercar.longitudinal_dampers
    for j in range(1, n - 1):
        conns.append(Connection(
            f"inter-car {j + 1}", "rotational_spring_damper", cars[j].name, "rear",
            cars[j - 1].name, "front", station=j,
            params=dict(k_yaw=ic.yaw_stiffness, k_roll=ic.roll_stiffness, k_pitch=0.0,
                        c_yaw=ic.yaw_damping, c_roll=ic.roll_damping, c_pitch=ic.pitch_damping)))
        if ld is not None:
            from ..laws import damper_curve_slope
            conns.append(Connection(
                f"longitudinal dampers {j + 1}", "rotational_series_damper", cars[j].name,
                "rear", cars[j - 1].name, "front", station=j,
                path=f"intercar_types.{ic.name}.longitudinal_dampers",
                params=dict(rotation="yaw", series_stiffness=ld.series_stiffness,
                            damping=damper_curve_slope(np.array(ld.velocities),
                                                       np.array(ld.forces)),
                            lever_arm=ld.lateral_offset, velocities=tuple(ld.velocities),
                            forces=tuple(ld.forces))))
    for end, j, car, side in ((train.rear_end, 0, cars[0], "rear"),
                              (train.front_end, n - 1, cars[-1], "front")):
        if end.condition == "restrained":
            conns.append(Connection(
                f"{side} end restraint", "track_restraint", car.name, side, "track", station=j,
                params=dict(lateral_stiffness=end.lateral_stiffness,
                            lateral_damping=end.lateral_damping,
                            yaw_stiffness=end.yaw_stiffness, yaw_damping=end.yaw_damping)))
    return Topology(tuple(cars + rodales), tuple(conns), tuple(constraints), tuple(coords), n)


def _thesis_order(n_cars):
    """Cars; then per rodal its body, contact and air springs; then the joints; the ends —
    the order of the thesis's assembly (internal states of series elements keep it)."""
    def order(bodies, conns):
        cars, rods = bodies[:n_cars], bodies[n_cars:]
        by = {}
        for e in conns:
            by.setdefault(e.name.split(" ")[0], []).append(e)
        out = list(cars)
        contacts, airs = by.get("contact", []), by.get("air", [])
        nish = [e for e in airs if e.name.endswith(" nishimura")]
        airs = [e for e in airs if not e.name.endswith(" nishimura")]
        for j, r in enumerate(rods):
            out += [r, contacts[j], airs[j]] + ([nish[j]] if nish else [])
        rest = [e for e in conns if e.kind in ("intercar",)]
        out += rest + [e for e in conns if e.kind == "end"]
        assert len(out) == len(bodies) + len(conns)
        return out
    return order


def assemble_talgo(train: Train) -> Model:
    """The linear model of a Talgo set from its topology."""
    c = train.contact
    geo = joly_geometry(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    g = train.options.gravity
    extra = None
    if train.options.carbody_gravity_roll:
        # rolling about the articulation line lowers a centre of mass h above it by h φ²/2:
        # a negative (toppling) stiffness −m g h, an option (not in the thesis)
        extra = {f"car {k + 1}": np.diag([0.0, 0.0, -car.mass * g * car.cg_height, 0.0, 0.0])
                 for k, car in enumerate(train.cars)}
    keep_roll = train.options.rodal_roll_in_suspension
    notes = ("rodal roll kept in suspension terms" if keep_roll
             else "rodal roll and vertical dropped from suspension terms (thesis §5.6.2)",)
    if train.options.carbody_gravity_roll:
        notes += ("carbody gravitational roll stiffness −m g h included",)
    solid = tuple(gear.wheels == "solid" for gear in train.running_gears)
    return model_from_topology(train, talgo_topology(train), contact=c, geometry=geo,
                               solid=solid, gravity=g, notes=notes, extra_stiffness=extra,
                               element_order=_thesis_order(train.n_cars))
