"""Building blocks shared by the bogie-vehicle builders (:mod:`.bogie`, :mod:`.jakobs`,
:mod:`.consist`): bodies placed in the consist, markers at track-frame points, the wheelset's
rigid-contact constraints, a two-axle bogie with its primary suspension, a bogie's secondary
suspension.

Geometry: a body's reference point is its centre of mass at (x, 0, height) in the consist
frame (x from the rear coupling point, z above the rail plane); an element acts at one point P
of that frame, and :meth:`BodyDraft.marker` places a marker on each body it joins at P (for
the elements along the track axes used here this is exact: an element along x does not see
its points' x, one along y their y, one along z their z — ``docs/vehicles.md``).

Coordinate names: a body's own degrees of freedom are ``"<body>.<dof>"`` with the body name
without spaces (``"car1.y"``, ``"bogie2.yaw"``, ``"wheelset3.y"``, ``"powercar1.roll"``); an
articulation point's displacements ``"art<j>.y"``, ``"art<j>.z"``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..topology import BODY_DOFS, Body, Connection, Constraint, Coordinate, Marker
from ..track_inputs import track_rows

__all__ = ["BodyDraft", "Part", "coordinate_name", "own_coordinates", "wheelset_constraints",
           "bogie_part", "secondary_connections", "as_bodies", "station_offset_rows",
           "CATEGORIES"]

#: Motion categories of the bodies' degrees of freedom (y, z, roll, pitch, yaw), for mode
#: labels (``linear.modal.label_modes``): a wheelset's roll follows its lateral displacement.
CATEGORIES = {
    "car": ("car lateral", "car bounce", "car roll", "car pitch", "car yaw"),
    "bogie": ("bogie lateral", "bogie bounce", "bogie roll", "bogie pitch", "bogie yaw"),
    "wheelset": ("wheelset lateral", "wheelset bounce", "wheelset lateral", "wheelset pitch",
                 "wheelset yaw"),
}


@dataclass
class BodyDraft:
    """A body being built: markers are added as elements are attached (:meth:`marker`)."""

    name: str
    kind: str
    mass: float
    inertia: tuple[float, float, float]
    x: float
    height: float
    dofs: tuple[str, ...] = BODY_DOFS
    station: int | None = None
    spin_inertia: float = 0.0
    wheel_radius: float = 0.0
    markers: dict = field(default_factory=dict)
    floor_height: float | None = None

    def marker(self, label: str, x: float, y: float, z: float) -> str:
        """A marker at the consist-frame point (x, y, z) [m]; returns its name."""
        self.markers[label] = Marker(label, x - self.x, y, z - self.height)
        return label

    def body(self) -> Body:
        return Body(self.name, self.kind, self.mass, self.inertia, dofs=self.dofs,
                    markers=tuple(self.markers.values()), station=self.station, x=self.x,
                    height=self.height, spin_inertia=self.spin_inertia,
                    wheel_radius=self.wheel_radius, categories=CATEGORIES.get(self.kind, ()),
                    floor_height=self.floor_height)


@dataclass
class Part:
    """The bodies, connections, constraints and coordinates of one vehicle; ``coords`` are
    ``(x, Coordinate)`` pairs (sorted by x when the consist is put together); ``rear`` and
    ``front`` its coupling points as (BodyDraft or body name, marker name)."""

    bodies: list = field(default_factory=list)
    connections: list = field(default_factory=list)
    constraints: list = field(default_factory=list)
    coords: list = field(default_factory=list)
    rear: tuple | None = None
    front: tuple | None = None


def coordinate_name(body: str, dof: str) -> str:
    return f"{body.replace(' ', '')}.{dof}"


def own_coordinates(b: BodyDraft, dofs=None) -> list[tuple[float, Coordinate]]:
    """A body's own degrees of freedom as independent coordinates."""
    return [(b.x, Coordinate(coordinate_name(b.name, d), (((b.name, d), 1.0),),
                             "m" if d in ("y", "z") else "rad"))
            for d in (dofs or b.dofs)]


def wheelset_constraints(name: str, station: int, n_stations: int, geometry, e0: float,
                         r0: float) -> list[Constraint]:
    """The linearised rigid contact of a wheelset (as the Talgo rodal, Joly eq. 3.4): its
    vertical follows the level, z = z_v, and its roll θ = κ (y − y_a + r0 θc) + θc."""
    rows = track_rows(station, n_stations, geometry, e0, r0)
    return [Constraint(f"{name} contact vertical", (((name, "z"), 1.0),), rows["level"],
                       kind="contact"),
            Constraint(f"{name} contact roll", (((name, "roll"), 1.0),
                                                ((name, "y"), -geometry.roll_slope)),
                       rows["theta"], kind="contact")]


def _kd(p, scale: float = 1.0) -> dict:
    return {k: scale * getattr(p, k) for k in ("kx", "ky", "kz", "cx", "cy", "cz")}


def bogie_part(name: str, bogie, x: float, first_wheelset: int, first_station: int,
               n_stations: int, geometry, contact) -> tuple[BodyDraft, Part]:
    """A two-axle bogie frame at x [m] with its wheelsets, primary suspension and contacts.

    Wheelsets ``"wheelset <first_wheelset>"`` (rear) and the next (front), at x ∓ b (b the
    semi-wheelbase), dofs y, z, roll, yaw with z and roll eliminated by the rigid contact
    (:func:`wheelset_constraints`); the wheels spin at V/r0 (gyroscopic term from
    ``spin_inertia``). Primary: one ``spring_damper`` per axlebox at (x ∓ b, ±s_p, h_p)."""
    w, p = bogie.wheelset, bogie.primary
    r0 = contact.r0
    frame = BodyDraft(name, "bogie", bogie.mass,
                      (bogie.roll_inertia, bogie.pitch_inertia, bogie.yaw_inertia),
                      x, bogie.cg_height)
    part = Part()
    b = 0.5 * bogie.wheelbase
    h_p = p.height if p.height > 0.0 else r0
    wheelsets = []
    for i, xw in enumerate((x - b, x + b)):
        st = first_station + i
        ws = BodyDraft(f"wheelset {first_wheelset + i}", "wheelset", w.mass,
                       (w.roll_inertia, 0.0, w.yaw_inertia), xw, r0,
                       dofs=("y", "z", "roll", "yaw"), station=st,
                       spin_inertia=w.spin_inertia, wheel_radius=r0)
        wheelsets.append(ws)
        part.constraints += wheelset_constraints(ws.name, st, n_stations, geometry,
                                                 contact.e0, r0)
        part.connections.append(Connection(f"contact {ws.name}", "wheel_rail_contact",
                                           ws.name, "", "track", station=st))
        for side, y in (("left", p.semi_spacing), ("right", -p.semi_spacing)):
            label = f"axlebox {side}"
            frame.marker(f"{ws.name} {label}", xw, y, h_p)
            ws.marker(label, xw, y, h_p)
            part.connections.append(Connection(
                f"primary {ws.name.split()[-1]} {side}", "spring_damper", frame.name,
                f"{ws.name} {label}", ws.name, label, params=_kd(p), station=st))
    part.bodies = [wheelsets[0], frame, wheelsets[1]]
    part.coords = (own_coordinates(wheelsets[0], ("y", "yaw")) + own_coordinates(frame)
                   + own_coordinates(wheelsets[1], ("y", "yaw")))
    return frame, part


def secondary_connections(car: BodyDraft, frame: BodyDraft, sec, station: int,
                          scale: float = 1.0, tag: str = "") -> list[Connection]:
    """Secondary suspension between a bogie frame and a carbody, above the bogie centre.

    Per side a ``spring_damper`` (air spring or coil nest, linear) at (x_b, ±s, h); a lateral
    damper (``series_damper`` along y, or a viscous ``spring_damper`` when it has no series
    stiffness) at the centre line; two yaw dampers (``series_damper`` along x) at ±s_yd; an
    ``anti_roll_bar``; a lateral ``bump_stop``. ``scale`` shares a bogie between two carbodies
    of a Jakobs set (each takes half of every element)."""
    x = frame.x
    pre = f"secondary {frame.name.split()[-1]}{tag}"
    out = []

    def link(label, kind, y, z, params):
        m = f"{frame.name}{tag} {label}"
        car.marker(m, x, y, z)
        frame.marker(m, x, y, z)
        out.append(Connection(f"{pre} {label}", kind, car.name, m, frame.name, m,
                              params=params, station=station))

    # per side, one spring_damper per distinct point of the x, y and z springs
    s_x = sec.longitudinal_semi_spacing or sec.semi_spacing
    h_x, h_y = sec.longitudinal_height or sec.height, sec.lateral_height or sec.height
    kd = _kd(sec, scale)
    for side, sign in (("left", 1.0), ("right", -1.0)):
        points = {}
        for axis, pt in (("z", (sec.semi_spacing, sec.height)), ("y", (sec.semi_spacing, h_y)),
                         ("x", (s_x, h_x))):
            points.setdefault(pt, []).append(axis)
        for i, ((y, z), axes) in enumerate(points.items()):
            params = {k: (v if k[1] in axes else 0.0) for k, v in kd.items()}
            label = f"spring {side}" + ("" if i == 0 else f" {''.join(sorted(axes))}")
            link(label, "spring_damper", sign * y, z, params)
    ld = sec.lateral_damper
    if ld is not None:
        if ld.series_stiffness > 0.0:
            link("lateral damper", "series_damper", 0.0, ld.height,
                 _series_params("y", ld, scale))
        else:
            link("lateral damper", "spring_damper", 0.0, ld.height,
                 dict(kx=0.0, ky=0.0, kz=0.0, cx=0.0, cy=scale * ld.damping, cz=0.0))
    yd = sec.yaw_dampers
    if yd is not None:
        for side, y in (("left", yd.semi_spacing), ("right", -yd.semi_spacing)):
            if yd.series_stiffness > 0.0:
                link(f"yaw damper {side}", "series_damper", y, yd.height,
                     _series_params("x", yd, scale))
            else:
                link(f"yaw damper {side}", "spring_damper", y, yd.height,
                     dict(kx=0.0, ky=0.0, kz=0.0, cx=scale * yd.damping, cy=0.0, cz=0.0))
    if sec.anti_roll_bar is not None:
        link("anti-roll bar", "anti_roll_bar", 0.0, sec.height,
             dict(k_roll=scale * sec.anti_roll_bar))
    bs = sec.bump_stop
    if bs is not None:
        link("bump stop", "bump_stop", 0.0, bs["height"],
             dict(axis="y", clearance=bs["clearance"], stiffness=scale * bs["stiffness"]))
    return out


def _series_params(axis: str, damper, scale: float) -> dict:
    """``series_damper`` parameters of a consist's damper (``spec.vehicles.Damper``), its
    forces shared by ``scale`` (a Jakobs bogie's half to each carbody)."""
    out = dict(axis=axis, series_stiffness=scale * damper.series_stiffness,
               damping=scale * damper.damping, blow_off_force=scale * damper.blow_off_force,
               blow_off_damping=scale * damper.blow_off_damping)
    if damper.velocities:
        out.update(velocities=damper.velocities,
                   forces=tuple(scale * f for f in damper.forces))
    return out


def as_bodies(drafts) -> tuple[Body, ...]:
    return tuple(d.body() if isinstance(d, BodyDraft) else d for d in drafts)


def station_offset_rows(row: np.ndarray | None, offset: int, n_total: int):
    """A track-input row of a sub-topology with its own stations, placed in the consist's."""
    if row is None:
        return None
    out = np.zeros(3 * n_total)
    out[3 * offset:3 * offset + row.size] = row
    return out
