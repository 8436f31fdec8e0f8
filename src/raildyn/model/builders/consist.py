"""A mixed consist as one topology: cars on two bogies (:mod:`.bogie`), Jakobs-bogie sets
(:mod:`.jakobs`) and an articulated Talgo-type set (:mod:`.talgo`), coupled end to end
(``docs/vehicles.md``).

Consecutive vehicles are joined by a ``coupler`` (linear springs and dampers along x, y, z)
between their coupling points. Where the articulated set is coupled to a vehicle, its end
rodal's guidance is referred to that vehicle's carbody as an intermediate rodal's is to its
two cars, ψ_end = (β_endcar + ψ_neighbour)/2 (the linkage between consecutive bodies, Talgo
practice), instead of the free-end law ψ_1 = (3/2)β_1 − (1/2)β_2 (eq. 5.4). The end rodal
stays the end car's running gear; the coupled vehicle runs on its own bogies.

Naming: carbodies of bogie cars are ``"car <i>"`` in a consist of bogie cars only and
``"power car <i>"`` when the consist has an articulated or Jakobs set; the set's carbodies are
``"car <k>"`` (a Talgo set's from 1, a Jakobs set's after them); bogies ``"bogie <b>"`` and
wheelsets ``"wheelset <2b−1>"``, ``"wheelset <2b>"`` along the consist from the rear; running
gears (stations) are numbered along the consist from the rear, wheelsets and rodals alike.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...contact.linear import joly_geometry
from ...errors import InputError
from ...spec.vehicles import ArticulatedSet, BogieCar, Consist, JakobsSet
from ..kinds import KINDS, check_params
from ..linear_model import Model
from ..topology import TRACK, Connection, Topology
from . import model_from_topology
from .bogie import bogie_car_part
from .jakobs import jakobs_part
from .parts import Part, as_bodies, station_offset_rows
from .talgo import talgo_topology

__all__ = ["consist_topology", "assemble_consist"]


def _n_stations(veh) -> int:
    if isinstance(veh, BogieCar):
        return 4
    if isinstance(veh, JakobsSet):
        return 2 * len(veh.bogies)
    return veh.train.n_rodales


def _talgo_part(veh: ArticulatedSet, rear, front, station0: int, n_total: int) -> Part:
    """The Talgo set's topology, its stations and positions placed in the consist's.

    Its bodies' heights, above the set's articulations in its own file, are placed
    ``veh.articulation_height`` above the rail plane, as the coupled vehicles' are: the track
    frames roll about the rail plane, and a body's height sets the lateral offset of its
    frame between two stations in a cant transition (:mod:`raildyn.simulation.
    topology_kernel`, "Track frames"); with the set's own convention a coupler to a power
    car would be strained there by the cant change times the articulations' height
    (``docs/findings.md``, "Articulated set's heights in a consist")."""
    t = veh.train
    topo = talgo_topology(t, rear_neighbour=rear, front_neighbour=front)
    part = Part()
    h = veh.articulation_height
    part.bodies = [dataclasses.replace(
        b, x=b.x + veh.x0, height=b.height + h,
        floor_height=None if b.floor_height is None else b.floor_height + h,
        station=None if b.station is None else b.station + station0) for b in topo.bodies]
    part.constraints = [dataclasses.replace(c, input_row=station_offset_rows(
        c.input_row, station0, n_total)) for c in topo.constraints]
    part.connections = [dataclasses.replace(c, station=None if c.station is None
                                            else c.station + station0)
                        for c in topo.connections]
    part.coords = [(0.0, q) for q in topo.coordinates]
    part.rear = ("car 1", "rear")
    part.front = (f"car {t.n_cars}", "front")
    return part


def _name(entry) -> str:
    body, _ = entry
    return body if isinstance(body, str) else body.name


def consist_topology(consist: Consist) -> Topology:
    """Bodies, markers, constraints, independent coordinates and connections of a consist."""
    c = consist.contact
    geo = joly_geometry(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    vehicles = consist.vehicles
    has_set = any(not isinstance(v, BogieCar) for v in vehicles)
    n_total = consist.n_rodales
    talgo_cars = sum(v.train.n_cars for v in vehicles if isinstance(v, ArticulatedSet))
    parts: list[Part | None] = []
    station, bogie, power, car, art = 0, 1, 1, talgo_cars + 1, 1
    firsts = []
    for v in vehicles:
        firsts.append(station)
        common = dict(first_station=station, n_stations=n_total, geometry=geo, contact=c)
        if isinstance(v, BogieCar):
            name = f"power car {power}" if has_set else f"car {power}"
            parts.append(bogie_car_part(v, car_name=name, first_bogie=bogie, **common))
            power, bogie = power + 1, bogie + 2
        elif isinstance(v, JakobsSet):
            parts.append(jakobs_part(v, first_car=car, first_bogie=bogie,
                                     first_articulation=art, **common))
            car, bogie, art = car + len(v.carbodies), bogie + len(v.bogies), \
                art + len(v.carbodies) + 1
        else:
            parts.append(None)
        station += _n_stations(v)
    for i, v in enumerate(vehicles):       # the set's guidance needs its neighbours' names
        if isinstance(v, ArticulatedSet):
            rear = _name(parts[i - 1].front) if i > 0 else None
            front = _name(parts[i + 1].rear) if i < len(vehicles) - 1 else None
            parts[i] = _talgo_part(v, rear, front, firsts[i], n_total)
    bodies, conns, constraints, coords = [], [], [], []
    for i, (v, p) in enumerate(zip(vehicles, parts)):
        if i > 0:
            a, b = parts[i - 1].front, p.rear
            conns.append(Connection(f"coupler {i}", "coupler", _name(a), a[1], _name(b), b[1],
                                    params=dict(consist.couplers[i - 1]), station=firsts[i],
                                    path=f"couplings[{i - 1}]"))
        bodies += p.bodies
        constraints += p.constraints
        if isinstance(v, ArticulatedSet):
            conns += p.connections
        else:
            conns += [dataclasses.replace(cn, params=check_params(cn.kind, cn.params,
                                                                  cn.path or cn.name))
                      for cn in p.connections]
        # a bogie car's or Jakobs set's coordinates by position (banded matrices); the
        # articulated set keeps its own order (y, z, φ, u: its builder's, unchanged)
        ordered = p.coords if isinstance(v, ArticulatedSet) else sorted(p.coords,
                                                                        key=lambda t: t[0])
        coords += [q for _, q in ordered]
    conns = [dataclasses.replace(cn, params=check_params(cn.kind, cn.params, cn.path))
             if cn.kind == "coupler" else cn for cn in conns]
    bodies = as_bodies(bodies)
    conns += [_extra_element(e, i, bodies) for i, e in enumerate(consist.elements)]
    return Topology(bodies, tuple(conns), tuple(constraints), tuple(coords), n_total)


def _extra_element(e: dict, i: int, bodies) -> Connection:
    """A user's ``[[elements]]`` entry as a connection, its names checked (errors name the
    field, the value and what exists)."""
    path = f"elements[{i}]"
    if e["kind"] not in KINDS:
        raise InputError(f"{path}.kind", f"got {e['kind']!r}; expected one of "
                         f"{', '.join(sorted(KINDS))}")
    by_name = {b.name: b for b in bodies}
    for key in ("body_a", "body_b"):
        name = e[key]
        if name == TRACK and key == "body_b":
            continue
        if name not in by_name:
            raise InputError(f"{path}.{key}", f"got {name!r}; the bodies are "
                             f"{', '.join(repr(b) for b in by_name)}")
        marker = e["marker_" + key[-1]]
        known = [m.name for m in by_name[name].markers]
        if marker not in known:
            raise InputError(f"{path}.marker_{key[-1]}", f"got {marker!r}; body {name!r} has "
                             f"the markers {', '.join(repr(m) for m in known) or 'none'}")
    if e["body_a"] == e["body_b"]:
        raise InputError(f"{path}.body_b", f"got {e['body_b']!r}, the same body as body_a; "
                         "an element acts between two different bodies (or a body and the "
                         "track)")
    station = by_name[e["body_a"]].station
    if e["body_b"] == TRACK and station is None:
        raise InputError(f"{path}.body_b", "'track': only a running gear (wheelset, rodal) "
                         "can be anchored to the track")
    params = check_params(e["kind"], e["params"], f"{path}.params")
    return Connection(e["name"], e["kind"], e["body_a"], e["marker_a"], e["body_b"],
                      e["marker_b"], params=params, station=station or 0, path=path)


def assemble_consist(consist: Consist) -> Model:
    """The linear model of a consist from its topology."""
    c = consist.contact
    geo = joly_geometry(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    g = consist.options.gravity
    notes = ["wheelset roll and vertical from the linearised rigid contact (Joly, eq. 3.4)"]
    extra = None
    for v in consist.vehicles:
        if isinstance(v, ArticulatedSet):
            o = v.train.options
            notes.append("articulated set: rodal roll kept in suspension terms"
                         if o.rodal_roll_in_suspension else "articulated set: rodal roll "
                         "and vertical dropped from suspension terms (thesis §5.6.2)")
            if o.carbody_gravity_roll:
                extra = {f"car {k + 1}": np.diag([0.0, 0.0, -car.mass * g * car.cg_height,
                                                  0.0, 0.0])
                         for k, car in enumerate(v.train.cars)}
    solid = tuple(w == "solid" for w in consist.station_wheels)
    return model_from_topology(consist, consist_topology(consist), contact=c, geometry=geo,
                               solid=solid, gravity=g, notes=tuple(notes),
                               extra_stiffness=extra)
