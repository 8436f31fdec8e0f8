"""Element kinds: each registers its parameters (field, unit, range), how its local coordinates
follow from its markers, and its linearised matrices.

One registry serves every vehicle kind: a builder (:mod:`raildyn.model.builders`) writes a
:class:`~raildyn.model.topology.Connection` naming a kind and its parameters, and
:func:`build_elements` turns it into :class:`~raildyn.model.elements.Element` objects (the
kinematic maps J, E from the markers through the constraint elimination, and the local
matrices). The nonlinear kernel (:mod:`raildyn.simulation.topology_kernel`) reads the same
table: each kind names its compiled law (``law``, one of :mod:`raildyn.model.kind_laws`),
which takes the element's rows and the parameter vector of
:func:`raildyn.model.kind_laws.law_parameters`.

Adding an element kind is one :func:`register` call here when an existing law fits it; a new
law adds its branch in :mod:`raildyn.model.kind_laws` (``docs/architecture.md``).

Local coordinates and signs: a connection's deflection is marker a minus marker b
(``d = r_a − r_b``), its force on body a is ``−f(d, ḋ)`` and on body b ``+f``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..contact.linear import kalker_linear_wheelset
from ..errors import InputError
from ..spec.schema import Field
from .elements import Element
from .topology import FRAME, TRACK, Connection, Reduction
from .track_inputs import contact_inputs, track_rows

__all__ = ["ElementKind", "KINDS", "register", "build_elements", "BuildContext",
           "check_params"]

_pos = dict(minimum=0.0, exclusive_minimum=True)
_nonneg = dict(minimum=0.0, default=0.0)


@dataclass(frozen=True)
class BuildContext:
    """What an element kind may need beyond its markers: the constraint elimination, the
    linear contact (``spec.train.LinearContact``) and its Joly geometry, the static load on
    each station's wheels [N], whether each station's wheels are on a solid axle."""

    reduction: Reduction
    contact: object = None
    geometry: object = None
    loads: np.ndarray | None = None
    solid: tuple[bool, ...] = ()


@dataclass(frozen=True)
class ElementKind:
    """An element kind.

    Attributes
    ----------
    name : str
        The ``kind`` written in a connection.
    doc : str
        One line: what it is, its law, its source.
    fields : dict of str to Field
        Its parameters with unit and range (validated by :func:`check_params`).
    build : callable (Connection, BuildContext) -> list of Element
        Its local coordinates from the markers and its linearised matrices.
    law : str
        Name of its compiled force law in the nonlinear kernel.
    """

    name: str
    doc: str
    fields: dict
    build: Callable
    law: str


KINDS: dict[str, ElementKind] = {}


def register(name: str, doc: str, fields: dict, law: str):
    """Decorator: register ``build`` as element kind ``name``."""
    def wrap(build):
        KINDS[name] = ElementKind(name, doc, fields, build, law)
        return build
    return wrap


def check_params(kind: str, params: dict, path: str) -> dict:
    """Validate a connection's parameters against its kind's fields (unknown keys are errors)."""
    if kind not in KINDS:
        raise InputError(f"{path}.kind", f"got {kind!r}; expected one of "
                         f"{', '.join(sorted(KINDS))}")
    fields = KINDS[kind].fields
    unknown = sorted(set(params) - set(fields))
    if unknown:
        raise InputError(f"{path}.{unknown[0]}", f"unknown parameter of a {kind!r} element; "
                         f"it takes {', '.join(fields)}")
    out = {}
    for key, f in fields.items():
        if key in params:
            out[key] = f.check(params[key], f"{path}.{key}")
        elif f.required:
            raise InputError(f"{path}.{key}", f"missing; {f.doc} [{f.unit}]")
        else:
            out[key] = f.default
    return out


def build_elements(connections, ctx: BuildContext) -> list[Element]:
    """The elements of every connection, in order."""
    out: list[Element] = []
    for c in connections:
        out.extend(KINDS[c.kind].build(c, ctx))
    return out


# --- kinematics shared by the kinds -------------------------------------------------------

def _relative(c: Connection, red: Reduction) -> tuple[np.ndarray, np.ndarray]:
    """Deflection r_a − r_b of a connection's markers over q and r, (3, n) and (3, n_r).

    A track anchor (``body_b = "track"``) is the track centre line under ``c.station``: it
    moves laterally with the alignment and vertically with the level."""
    Ja, Ea = red.marker_rows(c.body_a, c.marker_a)
    if c.body_b == TRACK:
        Jb, Eb = np.zeros_like(Ja), np.zeros_like(Ea)
        Eb[1, 3 * c.station] = 1.0
        Eb[2, 3 * c.station + 1] = 1.0
    elif c.body_b == FRAME:     # a fixed point
        Jb, Eb = np.zeros_like(Ja), np.zeros_like(Ea)
    else:
        Jb, Eb = red.marker_rows(c.body_b, c.marker_b)
    return Ja - Jb, Ea - Eb


def _relative_rotation(c: Connection, red: Reduction) -> tuple[np.ndarray, np.ndarray]:
    """Rotation of body a minus body b (φ, χ, ψ), (3, n) and (3, n_r)."""
    Ja, Ea = red.rotation_rows(c.body_a, c.marker_a)
    if c.body_b in (TRACK, FRAME):
        return Ja, Ea
    Jb, Eb = red.rotation_rows(c.body_b, c.marker_b)
    return Ja - Jb, Ea - Eb


def _element(c: Connection, J, E, local, units, stiffness, damping, index=None, kind=None,
             **extra) -> Element:
    has_input = E is not None and bool((np.asarray(E) != 0.0).any())
    return Element(name=c.name, kind=kind or c.kind, J=np.array(J), local=tuple(local),
                   local_units=tuple(units), stiffness=stiffness, damping=damping,
                   index=c.station if index is None else index,
                   E=np.array(E) if has_input else None, **extra)


_AXES = ("x", "y", "z")
_ROTATIONS = ("roll", "pitch", "yaw")


# --- the kinds ----------------------------------------------------------------------------

@register("spring_damper",
          "linear spring and viscous damper between two markers along up to three track axes "
          "(force −k d − c ḋ on body a, d = r_a − r_b)",
          {**{f"k{a}": Field("float", "N/m", f"stiffness along {a}", **_nonneg) for a in _AXES},
           **{f"c{a}": Field("float", "N*s/m", f"viscous damping along {a}", **_nonneg)
              for a in _AXES}},
          law="linear")
def _spring_damper(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = _relative(c, ctx.reduction)
    p = c.params
    keep = [i for i, a in enumerate(_AXES) if p[f"k{a}"] > 0 or p[f"c{a}"] > 0]
    if not keep:
        return []
    return [_element(c, J[keep], E[keep], [f"d{_AXES[i]}" for i in keep], ["m"] * len(keep),
                     np.diag([p[f"k{_AXES[i]}"] for i in keep]),
                     np.diag([p[f"c{_AXES[i]}"] for i in keep]),
                     kind="suspension")]


@register("coupler",
          "coupler between two vehicles' ends: a linear spring and damper along the three "
          "track axes between the two coupling points (a spring_damper by another name)",
          {**{f"k{a}": Field("float", "N/m", f"stiffness along {a}", **_nonneg) for a in _AXES},
           **{f"c{a}": Field("float", "N*s/m", f"viscous damping along {a}", **_nonneg)
              for a in _AXES}},
          law="linear")
def _coupler(c: Connection, ctx: BuildContext) -> list[Element]:
    return [Element(**{**e.__dict__, "kind": "coupler"}) for e in _spring_damper(c, ctx)]


@register("rotational_spring_damper",
          "linear torsional springs and dampers on the relative rotations of two bodies "
          "(roll, pitch, yaw; moment −k Δθ − c Δθ̇ on body a) — inter-car joints, bushings",
          {**{f"k_{r}": Field("float", "N*m/rad", f"stiffness on relative {r}", **_nonneg)
              for r in _ROTATIONS},
           **{f"c_{r}": Field("float", "N*m*s/rad", f"damping on relative {r}", **_nonneg)
              for r in _ROTATIONS}},
          law="linear")
def _rotational(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = _relative_rotation(c, ctx.reduction)
    p = c.params
    order = (2, 0, 1)    # yaw, roll, pitch: the inter-car joint's order (eq. 5.20)
    return [_element(c, J[list(order)], E[list(order)],
                     [f"relative {_ROTATIONS[i]}" for i in order], ["rad"] * 3,
                     np.diag([p[f"k_{_ROTATIONS[i]}"] for i in order]),
                     np.diag([p[f"c_{_ROTATIONS[i]}"] for i in order]), kind="intercar")]


@register("anti_roll_bar",
          "anti-roll (torsion) bar: a torsional stiffness on the relative roll of two bodies "
          "[N·m/rad] (moment −k Δφ on body a)",
          {"k_roll": Field("float", "N*m/rad", "torsional stiffness on relative roll", **_pos)},
          law="linear")
def _anti_roll_bar(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = _relative_rotation(c, ctx.reduction)
    return [_element(c, J[[0]], E[[0]], ["relative roll"], ["rad"],
                     np.array([[c.params["k_roll"]]]), None, kind="suspension")]


@register("air_spring_pair",
          "two air springs at ±c about the markers (linear at low frequency; the Nishimura law "
          "in the nonlinear model): lateral and vertical at the markers, roll 2 c² k_z "
          "(thesis §5.4.2)",
          {"lateral_stiffness": Field("float", "N/m", "ky of one air spring", **_nonneg),
           "lateral_damping": Field("float", "N*s/m", "dy of one air spring", **_nonneg),
           "vertical_stiffness": Field("float", "N/m", "kz of one air spring", **_nonneg),
           "vertical_damping": Field("float", "N*s/m", "dz of one air spring", **_nonneg),
           "semi_spacing": Field("float", "m", "c: lateral half-distance of the two springs",
                                 minimum=0.1, maximum=2.5)},
          law="air_spring_pair")
def _air_spring_pair(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = _relative(c, ctx.reduction)
    Jr, Er = _relative_rotation(c, ctx.reduction)
    p = c.params
    two_c2 = 2.0 * p["semi_spacing"] ** 2
    return [_element(c, [J[1], J[2], Jr[0]], [E[1], E[2], Er[0]],
                     ("lateral", "vertical", "roll"), ("m", "m", "rad"),
                     np.diag([2 * p["lateral_stiffness"], 2 * p["vertical_stiffness"],
                              two_c2 * p["vertical_stiffness"]]),
                     np.diag([2 * p["lateral_damping"], 2 * p["vertical_damping"],
                              two_c2 * p["vertical_damping"]]), kind="suspension")]


@register("series_damper",
          "hydraulic damper with its mounts: a spring k_s in series with a damper of linear "
          "slope c (the force–velocity curve and blow-off in the nonlinear model), along one "
          "track axis between two markers — yaw dampers (x), lateral dampers (y); one internal "
          "state, the damper's stroke (Maxwell element, thesis §5.4.2)",
          {"axis": Field("choice", "", "track axis of the damper", choices=_AXES),
           "series_stiffness": Field("float", "N/m", "k_s of the damper and its mounts", **_pos),
           "damping": Field("float", "N*s/m", "c: slope of the force–velocity curve at 0",
                            **_pos),
           "blow_off_force": Field("float", "N", "force above which the relief valve opens "
                                   "(0: no blow-off; nonlinear model)", **_nonneg),
           "blow_off_damping": Field("float", "N*s/m", "slope beyond the blow-off",
                                     **_nonneg)},
          law="series_damper")
def _series_damper(c: Connection, ctx: BuildContext) -> list[Element]:
    J, E = _relative(c, ctx.reduction)
    i = _AXES.index(c.params["axis"])
    if E is not None and np.any(E[i] != 0.0):
        raise InputError(c.path or c.name, "a series damper to the track is not supported "
                         "(its stroke would need the track input's rate)")
    return [Element(name=c.name, kind="suspension", J=J[[i]], local=(f"d{_AXES[i]}",),
                    local_units=("m",),
                    series_stiffness=np.array([c.params["series_stiffness"]]),
                    series_damping=np.array([c.params["damping"]]),
                    index=c.station or 0)]


@register("rotational_series_damper",
          "a pair of dampers at ±d acting on a relative rotation (rigid-front inter-car "
          "dampers): torsional series stiffness 2 k_s d², damping 2 c d²; one internal state",
          {"rotation": Field("choice", "", "relative rotation it acts on",
                             choices=_ROTATIONS),
           "series_stiffness": Field("float", "N/m", "k_s of one damper and its mounts", **_pos),
           "damping": Field("float", "N*s/m", "c: linear slope of one damper", **_pos),
           "lever_arm": Field("float", "m", "d: the dampers' offset from the joint", **_pos)},
          law="rotational_series_damper")
def _rotational_series_damper(c: Connection, ctx: BuildContext) -> list[Element]:
    J, _ = _relative_rotation(c, ctx.reduction)
    p = c.params
    i = _ROTATIONS.index(p["rotation"])
    d2 = 2.0 * p["lever_arm"] ** 2
    return [Element(name=c.name, kind="intercar", J=J[[i]], local=(f"relative {p['rotation']}",),
                    local_units=("rad",), series_stiffness=np.array([d2 * p["series_stiffness"]]),
                    series_damping=np.array([d2 * p["damping"]]), index=c.station or 0)]


@register("bump_stop",
          "lateral bump stop: no force inside the clearance, k (|d| − clearance) beyond it "
          "(the linear model sees k only when the clearance is 0)",
          {"axis": Field("choice", "", "track axis", choices=_AXES, default="y"),
           "clearance": Field("float", "m", "free travel each side before contact",
                              minimum=0.0, maximum=0.2),
           "stiffness": Field("float", "N/m", "stiffness once in contact", **_pos)},
          law="bump_stop")
def _bump_stop(c: Connection, ctx: BuildContext) -> list[Element]:
    if c.params["clearance"] > 0.0:
        return []     # no force about the centred position: nothing in the linear model
    J, E = _relative(c, ctx.reduction)
    i = _AXES.index(c.params["axis"])
    return [_element(c, J[[i]], E[[i]], [f"d{_AXES[i]}"], ["m"],
                     np.array([[c.params["stiffness"]]]), None, kind="suspension")]


_RESTRAINT_FIELDS = {
    "lateral_stiffness": Field("float", "N/m", "lateral stiffness", **_nonneg),
    "lateral_damping": Field("float", "N*s/m", "lateral damping", **_nonneg),
    "yaw_stiffness": Field("float", "N*m/rad", "yaw stiffness", **_nonneg),
    "yaw_damping": Field("float", "N*m*s/rad", "yaw damping", **_nonneg)}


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
