"""Train and rig descriptions: TOML → validated, immutable objects.

A train file describes a whole articulated trainset once: car types, running-gear types,
suspension and inter-car element types, the linear contact parameters, the composition (the
sequence of car types, with repeats written ``"intermediate*11"``) and optional end conditions.
A rig file describes a single wheelset on a test rig (the classical validation case).

Conventions (``docs/nomenclature.md``): x forward, y left, z up. Cars are numbered from the rear:
car j spans articulation E_j → E_{j+1}, E_{j+1} ahead of E_j, so the first car in
``composition`` is the rear car and the last is the leading car. Rodal j sits at E_j and supports
car j; the last rodal N supports car N−1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..errors import InputError, ModelError
from .composition import MAX_CARS, check_train_size, expand_composition
from .schema import (Field, ListOf, MapOf, Table, apply_overrides, read_toml, validate)

__all__ = ["CarType", "RunningGearType", "AirSpringType", "NishimuraAirSpring", "NonlinearData", "InterCarType", "LinearContact",
           "EndRestraint", "Train", "Rig", "load", "parse", "TRAIN_SCHEMA", "RIG_SCHEMA",
           "MIN_CARS", "MAX_CARS", "check_train_size", "wheel_creep_laws"]

# The end-rodal guidance law (eq. 5.4) uses the relative angle of the two cars at that end,
# so a set needs at least two cars. The thesis (§5.2.2) asks for five because its recursive
# equations for y1..y3 and yN-2..yN must not overlap; assembly by elements does not need that.
MIN_CARS = 2

_pos = dict(minimum=0.0, exclusive_minimum=True)
_nonneg = dict(minimum=0.0)

CAR = Table({
    "mass": Field("float", "kg", "carbody mass", **_pos),
    "roll_inertia": Field("float", "kg*m^2", "Ix about the carbody centre of mass", **_pos),
    "pitch_inertia": Field("float", "kg*m^2", "Iy about the carbody centre of mass", **_pos),
    "yaw_inertia": Field("float", "kg*m^2", "Iz about the carbody centre of mass", **_pos),
    "length": Field("float", "m", "distance between its two articulations a_j",
                    minimum=1.0, maximum=60.0),
    "cg_height": Field("float", "m", "centre of mass height above the articulations h_j",
                       minimum=-2.0, maximum=3.0),
    "suspension": Field("str", "", "name of the [suspensions.*] type supporting this car"),
    "running_gear": Field("str", "", "name of the [running_gears.*] type under this car"),
}, doc="a carbody type")

RUNNING_GEAR = Table({
    "wheels": Field("choice", "", "independent wheels (rodal, f11 = 0) or a solid axle",
                    choices=("independent", "solid"), default="independent"),
    "mass": Field("float", "kg", "mass of the running gear (frame, axle, wheels)", **_pos),
    "roll_inertia": Field("float", "kg*m^2", "Ix of the running gear", **_pos),
    "yaw_inertia": Field("float", "kg*m^2", "Iz of the running gear", **_pos),
    "wheel_spin_inertia": Field("float", "kg*m^2",
                                "Iy of the rotating masses (both wheels together)", **_nonneg),
}, doc="a running-gear (rodal) type")

AIR_SPRING = Table({
    "vertical_stiffness": Field("float", "N/m", "kz of one air spring", **_nonneg),
    "vertical_damping": Field("float", "N*s/m", "dz of one air spring", **_nonneg),
    "lateral_stiffness": Field("float", "N/m", "ky of one air spring", **_nonneg),
    "lateral_damping": Field("float", "N*s/m", "dy of one air spring", **_nonneg),
    "height": Field("float", "m", "b: air-spring plane above the articulation",
                    minimum=-2.0, maximum=4.0),
    "semi_spacing": Field("float", "m", "c: lateral half-distance between the two air springs",
                          minimum=0.1, maximum=2.5),
    "nishimura": Table({
        "k1": Field("float", "N/m", "effective-area stiffness of one air spring (parallel "
                    "branch)", **_nonneg),
        "k2": Field("float", "N/m", "bellows volume stiffness (in series with k3 || c)", **_pos),
        "k3": Field("float", "N/m", "reservoir volume stiffness (parallel with the orifice)",
                    **_pos),
        "c": Field("float", "N*s/m", "orifice damping between bellows and reservoir", **_pos),
    }, doc="Nishimura air-spring model of one air spring (vertical; thesis §5.4.2 fig. 5.18), "
           "used (in place of kz, dz) when [nonlinear] air_spring_model = 'nishimura'",
        required=False),
}, doc="a car-rodal suspension type: two air springs (linear model)")

LONGITUDINAL_DAMPERS = Table({
    "series_stiffness": Field("float", "N/m", "ks of one damper (its rubber mounts and oil)",
                              **_pos),
    "lateral_offset": Field("float", "m", "d: each damper at ±d from the centre line",
                            minimum=0.1, maximum=2.0),
    "velocities": Field("floats", "m/s", "curve points, from 0, increasing", minimum=0.0),
    "forces": Field("floats", "N", "curve points, from 0, non-decreasing", minimum=0.0),
}, doc="rigid-front inter-car dampers: series stiffness + damper curve, two per joint",
    required=False)

INTER_CAR = Table({
    "yaw_stiffness": Field("float", "N*m/rad", "kψ between consecutive cars", default=0.0,
                           **_nonneg),
    "yaw_damping": Field("float", "N*m*s/rad", "dψ between consecutive cars", default=0.0,
                         **_nonneg),
    "longitudinal_dampers": LONGITUDINAL_DAMPERS,
    "roll_stiffness": Field("float", "N*m/rad", "kφ between consecutive cars", **_nonneg),
    "roll_damping": Field("float", "N*m*s/rad", "dφ between consecutive cars", **_nonneg),
    "pitch_damping": Field("float", "N*m*s/rad", "dϕ between consecutive cars", **_nonneg),
}, doc="an inter-car element type (eq. 5.20 and §5.4.2)")

CONTACT = Table({
    "r0": Field("float", "m", "nominal rolling radius", minimum=0.1, maximum=1.0),
    "e0": Field("float", "m", "half distance between the contact points", minimum=0.3,
                maximum=1.0),
    "gamma0": Field("float", "rad", "contact angle in the centred position", minimum=0.0,
                    maximum=0.8, exclusive_minimum=True),
    "rho_wheel": Field("float", "m", "ρ: transverse radius of the wheel profile (concave)",
                       **_pos),
    "rho_rail": Field("float", "m", "ρ': transverse radius of the rail head", **_pos),
    "f11": Field("float", "N", "Kalker longitudinal coefficient per wheel (solid axle only)",
                 default=0.0, **_nonneg),
    "f22": Field("float", "N", "Kalker lateral coefficient per wheel", **_nonneg),
    "f23": Field("float", "N*m", "Kalker lateral/spin coefficient per wheel", **_nonneg),
    "f33": Field("float", "N*m^2", "Kalker spin coefficient per wheel", **_nonneg),
}, doc="linear contact: Joly geometry (eq. 3.4-3.6) and Kalker coefficients (0.7 included)")

END = Table({
    "condition": Field("choice", "", "free end (thesis) or restrained to the track",
                       choices=("free", "restrained"), default="free"),
    "lateral_stiffness": Field("float", "N/m", "restraint of the end articulation", default=0.0,
                               **_nonneg),
    "lateral_damping": Field("float", "N*s/m", "restraint of the end articulation",
                             default=0.0, **_nonneg),
    "yaw_stiffness": Field("float", "N*m/rad", "yaw restraint of the end car", default=0.0,
                           **_nonneg),
    "yaw_damping": Field("float", "N*m*s/rad", "yaw restraint of the end car", default=0.0,
                         **_nonneg),
}, doc="end condition: a simple stand-in for a coupled power car", required=False)

MODEL = Table({
    "gravity": Field("float", "m/s^2", "acceleration of gravity", default=9.81,
                     minimum=0.0, maximum=30.0),
    "rodal_roll_in_suspension": Field(
        "bool", "", "keep the rodal roll θ = Γθ(u) in the suspension terms (§5.4.2 form); "
        "false drops it as the thesis's linear model does (§5.6.2)", default=False),
    "carbody_gravity_roll": Field(
        "bool", "", "add the carbody's gravitational roll stiffness −m g h (its centre of mass "
        "h above the articulation line it rolls about); absent in the thesis (§5.4.3)",
        default=False),
}, doc="modelling options", required=False)

NONLINEAR = Table({
    "wheel_profile": Field("str", "", "wheel profile for the rigid-contact tables (shipped "
                           "'S1002' or a profile file, relative to this file)",
                           default="S1002"),
    "wheel_profile_units": Field("choice", "", "length unit of a plain y, z wheel profile "
                                 "file (.csv, .txt) without a y_mm/y_m header",
                                 choices=("m", "mm"), default=None),
    "wheel_profile_z_axis": Field("choice", "", "direction of the z column of a plain y, z "
                                  "wheel profile file", choices=("up", "down"), default=None),
    "flange_back": Field("float", "m", "distance between the flange backs of the two wheels",
                         default=1.360, minimum=1.2, maximum=1.7),
    "young_modulus": Field("float", "Pa", "E of wheel and rail steel (Hertz)", default=2.1e11,
                           **_pos),
    "shear_modulus": Field("float", "Pa", "G of wheel and rail steel (Kalker)", default=8.0e10,
                           **_pos),
    "poisson_ratio": Field("float", "-", "ν of wheel and rail steel", default=0.28,
                           minimum=0.0, maximum=0.5),
    "kalker_correction": Field("float", "-", "factor on Kalker's coefficients (0.7 usual, "
                               "thesis §5.4.3)", default=0.7, minimum=0.01, maximum=1.5),
    "friction": Field("float", "-", "wheel-rail friction μ used when the track file gives none",
                      default=0.3, minimum=0.01, maximum=1.5),
    "creep_law": Field("str", "", "creep law name (raildyn.contact.creep.CREEP_LAWS)",
                       default="shen-hedrick-elkins"),
    "creep_laws": MapOf(Field("str", "", "creep law (a name of raildyn.contact.creep."
                              "CREEP_LAWS or 'none') of the wheels the key names: a contact "
                              "body's name as the run outputs name it (running_gear_body: "
                              "'wheelset 3', 'rodal 5'; wildcards allowed, 'wheelset *'), "
                              "optionally + '.left' or '.right' for one wheel; a later key "
                              "overrides an earlier one; the others run on creep_law; "
                              "topology kernel only"),
                        doc="creep laws of some wheels, in place of creep_law",
                        required=False, min_items=0),
    "air_spring_model": Field("choice", "", "vertical air-spring law: linear kz/dz or "
                              "Nishimura (needs [suspensions.*.nishimura]; the linear model "
                              "then carries its exact linearisation, internal states included)",
                              choices=("linear", "nishimura"), default="linear"),
    "u_max": Field("float", "m", "half range of the contact tables in lateral displacement",
                   default=0.012, minimum=0.002, maximum=0.03),
    "contact_table": Field("str", "", "a contact table computed by another tool (file, "
                           "relative to this file), used by the nonlinear kernels instead of "
                           "the table of wheel_profile on the track's rails (wheel_profile, "
                           "flange_back, u_max and the track's rail profile, gauge and "
                           "inclination then do not enter; the table's range is its own)",
                           default=None),
    "contact_table_format": Field("choice", "", "format of contact_table "
                                  "(raildyn.contact.external.FORMATS)",
                                  choices=("dytsi-rsgeo",), default="dytsi-rsgeo"),
}, doc="data of the nonlinear time simulation (raildyn.simulate)", required=False)

TRAIN_SCHEMA = Table({
    "name": Field("str", "", "a name for reports", default="train"),
    "composition": ListOf(Field("str", "", "car type name, or 'name*count'"),
                          doc="car types from the rear car to the leading car"),
    "intercar": Field("str", "", "name of the [intercar_types.*] type used at every joint"),
    "cars": MapOf(CAR, doc="car types"),
    "running_gears": MapOf(RUNNING_GEAR, doc="running-gear types"),
    "suspensions": MapOf(AIR_SPRING, doc="suspension types"),
    "intercar_types": MapOf(INTER_CAR, doc="inter-car element types"),
    "contact": CONTACT,
    "rear_end": END,
    "front_end": END,
    "model": MODEL,
    "nonlinear": NONLINEAR,
})

RIG_SCHEMA = Table({
    "name": Field("str", "", "a name for reports", default="rig"),
    "rig": Table({
        "wheels": Field("choice", "", "solid axle or independent wheels",
                        choices=("solid", "independent"), default="solid"),
        "mass": Field("float", "kg", "wheelset mass", **_pos),
        "roll_inertia": Field("float", "kg*m^2", "Ix", **_pos),
        "spin_inertia": Field("float", "kg*m^2", "Iy of the rotating masses", **_nonneg),
        "yaw_inertia": Field("float", "kg*m^2", "Iz", **_pos),
        "axle_load": Field("float", "N", "vertical load W on the two wheels", **_pos),
        "lateral_stiffness": Field("float", "N/m", "k_y to the fixed frame", **_nonneg),
        "yaw_stiffness": Field("float", "N*m/rad", "k_ψ to the fixed frame", **_nonneg),
        "lateral_damping": Field("float", "N*s/m", "to the fixed frame", default=0.0,
                                 **_nonneg),
        "yaw_damping": Field("float", "N*m*s/rad", "to the fixed frame", default=0.0,
                             **_nonneg),
    }, doc="a single wheelset held by springs to a fixed frame"),
    "contact": CONTACT,
    "model": MODEL,
})


@dataclass(frozen=True)
class CarType:
    name: str
    mass: float
    roll_inertia: float
    pitch_inertia: float
    yaw_inertia: float
    length: float
    cg_height: float
    suspension: str
    running_gear: str


@dataclass(frozen=True)
class RunningGearType:
    name: str
    wheels: str
    mass: float
    roll_inertia: float
    yaw_inertia: float
    wheel_spin_inertia: float


@dataclass(frozen=True)
class NishimuraAirSpring:
    """Nishimura air spring (one spring, vertical): k1 ∥ (k2 in series with (k3 ∥ c)).

    Force F = k1 x + k2 (x − x_r), with the internal coordinate x_r obeying
    c ẋ_r = k2 (x − x_r) − k3 x_r (bellows k2, reservoir k3, orifice c; §5.4.2 fig. 5.18).
    """

    k1: float
    k2: float
    k3: float
    c: float


@dataclass(frozen=True)
class AirSpringType:
    name: str
    vertical_stiffness: float
    vertical_damping: float
    lateral_stiffness: float
    lateral_damping: float
    height: float
    semi_spacing: float
    nishimura: NishimuraAirSpring | None = None


@dataclass(frozen=True)
class LongitudinalDampers:
    """Two rigid-front dampers per joint at ±d: series stiffness ks + force–velocity curve."""

    series_stiffness: float
    lateral_offset: float
    velocities: tuple[float, ...]
    forces: tuple[float, ...]


@dataclass(frozen=True)
class InterCarType:
    name: str
    yaw_stiffness: float
    yaw_damping: float
    roll_stiffness: float
    roll_damping: float
    pitch_damping: float
    longitudinal_dampers: LongitudinalDampers | None = None


@dataclass(frozen=True)
class LinearContact:
    r0: float
    e0: float
    gamma0: float
    rho_wheel: float
    rho_rail: float
    f11: float
    f22: float
    f23: float
    f33: float


@dataclass(frozen=True)
class EndRestraint:
    condition: str = "free"
    lateral_stiffness: float = 0.0
    lateral_damping: float = 0.0
    yaw_stiffness: float = 0.0
    yaw_damping: float = 0.0


@dataclass(frozen=True)
class ModelOptions:
    gravity: float = 9.81
    rodal_roll_in_suspension: bool = False
    carbody_gravity_roll: bool = False


@dataclass(frozen=True)
class NonlinearData:
    """Data of the nonlinear simulation (``[nonlinear]``; every field documented in the schema)."""

    wheel_profile: str = "S1002"
    wheel_profile_units: str | None = None
    wheel_profile_z_axis: str | None = None
    flange_back: float = 1.360
    young_modulus: float = 2.1e11
    shear_modulus: float = 8.0e10
    poisson_ratio: float = 0.28
    kalker_correction: float = 0.7
    friction: float = 0.3
    creep_law: str = "shen-hedrick-elkins"
    creep_laws: tuple[tuple[str, str], ...] = ()
    """``[nonlinear.creep_laws]``: (key, law) pairs in file order (:func:`wheel_creep_laws`)."""
    air_spring_model: str = "linear"
    u_max: float = 0.012
    contact_table: str | None = None
    contact_table_format: str = "dytsi-rsgeo"


def _check_law_name(law: str, path: str, source: str | None) -> None:
    """A known creep law's name or ``"none"``, else an InputError at ``path``."""
    if law == "none":
        return
    from ..contact.creep import CREEP_LAWS, get_creep_law
    try:
        get_creep_law(law)
    except InputError:
        raise InputError(path, f"got {law!r}; expected one of {', '.join(CREEP_LAWS)} or "
                         "'none' (no tangential forces)", source) from None


def wheel_creep_laws(default: str, overrides, bodies, path: str = "nonlinear.creep_laws"
                     ) -> list[tuple[str, str]]:
    """The creep law of each wheel: [(left, right)] per contact body of ``bodies`` (names),
    ``default`` where no key of ``overrides`` ((key, law) pairs, later keys winning) names
    the wheel. A key is a shell-style pattern on the body's name (:func:`fnmatch.fnmatchcase`),
    optionally with ``.left`` or ``.right`` for one wheel; a key that names no wheel is an
    InputError naming it and the contact bodies.
    """
    from fnmatch import fnmatchcase
    laws = [[default, default] for _ in bodies]
    for key, law in overrides:
        pattern, sides = key, (0, 1)
        for suffix, side in ((".left", 0), (".right", 1)):
            if key.endswith(suffix):
                pattern, sides = key[: -len(suffix)], (side,)
        hit = [i for i, name in enumerate(bodies) if fnmatchcase(name, pattern)]
        if not hit:
            shown = ", ".join(repr(b) for b in bodies[:6]) + (" …" if len(bodies) > 6 else "")
            raise InputError(f'{path}."{key}"', f"names no wheel of this train; its contact "
                             f"bodies are {shown} (each optionally with .left or .right)")
        for i in hit:
            for side in sides:
                laws[i][side] = law
    return [tuple(pair) for pair in laws]


def nonlinear_data(d: Mapping[str, Any] | None, source: str | None) -> NonlinearData:
    """:class:`NonlinearData` from the validated ``[nonlinear]`` table: ``contact_table``
    resolved relative to the description file ``source`` and checked to be a file,
    ``wheel_profile`` checked to be a shipped name or a file (when no contact_table replaces
    it) and ``creep_law`` to be a known law or ``"none"``."""
    if not d:
        return NonlinearData()
    if d.get("creep_law") is not None:
        _check_law_name(d["creep_law"], "nonlinear.creep_law", source)
    laws = d.get("creep_laws") or {}
    for key, name in laws.items():
        _check_law_name(name, f'nonlinear.creep_laws."{key}"', source)
    d = {**d, "creep_laws": tuple((str(k), str(v)) for k, v in laws.items())}
    if d.get("contact_table") is None and d.get("wheel_profile") is not None:
        from ..contact.profiles import check_profile_source
        d = {**d, "wheel_profile": check_profile_source(
            d["wheel_profile"], "nonlinear.wheel_profile", source, kind="wheel",
            units=d.get("wheel_profile_units"), z_axis=d.get("wheel_profile_z_axis"),
            format_fields=("nonlinear.wheel_profile_units", "nonlinear.wheel_profile_z_axis"))}
    path = d.get("contact_table")
    if path is not None:
        p = Path(path)
        if not p.is_absolute() and source is not None:
            p = Path(source).resolve().parent / p
        if not p.is_file():
            raise InputError("nonlinear.contact_table", f"got {path!r}: {str(p)!r} is not a "
                             "file (a path relative to this description file)")
        d = {**d, "contact_table": str(p)}
    return NonlinearData(**d)


@dataclass(frozen=True)
class Train:
    """A validated articulated trainset. ``cars`` runs from the rear car to the leading car."""

    name: str
    cars: tuple[CarType, ...]
    running_gears: tuple[RunningGearType, ...]   # one per rodal, N = len(cars) + 1
    suspensions: tuple[AirSpringType, ...]       # one per rodal
    supported_car: tuple[int, ...]               # index of the car each rodal supports
    intercar: InterCarType
    contact: LinearContact
    rear_end: EndRestraint
    front_end: EndRestraint
    options: ModelOptions
    source: str | None = None
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)
    nonlinear: NonlinearData = field(default_factory=NonlinearData)

    @property
    def n_cars(self) -> int:
        return len(self.cars)

    @property
    def n_rodales(self) -> int:
        return len(self.cars) + 1


@dataclass(frozen=True)
class Rig:
    """A validated single-wheelset test rig."""

    name: str
    wheels: str
    mass: float
    roll_inertia: float
    spin_inertia: float
    yaw_inertia: float
    axle_load: float
    lateral_stiffness: float
    yaw_stiffness: float
    lateral_damping: float
    yaw_damping: float
    contact: LinearContact
    options: ModelOptions
    source: str | None = None
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)


def load(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Train | Rig:
    """Read a train or rig description.

    Parameters
    ----------
    path : path-like
        TOML file. A file with a ``[rig]`` table is a rig, otherwise a train.
    overrides : mapping, optional
        Dotted-path replacements applied before validation, e.g.
        ``{"cars.intermediate.mass": 15000}`` (values may be TOML strings, as from the CLI).
    """
    data = read_toml(path)
    try:
        return parse(data, overrides, source=str(path))
    except InputError as exc:
        if exc.source is None:
            raise InputError(exc.path, exc.message, source=str(path)) from None
        raise


def parse(data: Mapping[str, Any], overrides: Mapping[str, Any] | None = None,
          source: str | None = None) -> Train | Rig:
    """Validate raw TOML data (a dict) into a :class:`Train` or :class:`Rig`."""
    raw = apply_overrides(dict(data), overrides)
    if "rig" in raw:
        return _parse_rig(raw, source)
    if "lateral_model" in raw:   # simplified lateral model, thesis §5.7
        from ..lateral.spec import parse_lateral
        return parse_lateral(raw, source)
    return _parse_train(raw, source)


def _contact(d: Mapping[str, Any], wheels_solid: bool, path: str) -> LinearContact:
    c = LinearContact(**d)
    if c.rho_wheel <= c.rho_rail:
        raise InputError(f"{path}.rho_wheel", f"got {c.rho_wheel!r}; Joly's geometry needs the "
                         f"wheel radius ρ larger than the rail radius ρ' = {c.rho_rail!r}")
    if c.e0 - c.r0 * c.gamma0 <= 0:
        raise InputError(f"{path}.gamma0", f"got {c.gamma0!r}; needs e0 − r0·γ0 > 0")
    if not wheels_solid and c.f11 != 0.0:
        raise InputError(f"{path}.f11", f"got {c.f11!r}; independent wheels carry no "
                         "longitudinal creep force: leave f11 out or set 0")
    if wheels_solid and c.f11 <= 0.0:
        raise InputError(f"{path}.f11", f"got {c.f11!r}; a solid axle needs f11 > 0")
    return c


def _parse_rig(raw: Mapping[str, Any], source: str | None) -> Rig:
    d = validate(raw, RIG_SCHEMA)
    r = d["rig"]
    opts = ModelOptions(**(d["model"] or {})) if d["model"] else ModelOptions()
    return Rig(name=d["name"], contact=_contact(d["contact"], r["wheels"] == "solid", "contact"),
               options=opts, source=source, raw=raw, **r)


def _intercar(name: str, d: Mapping[str, Any]) -> InterCarType:
    from ..model.laws import check_damper_curve
    path = f"intercar_types.{name}"
    ld = d.get("longitudinal_dampers")
    if ld is not None:
        if d["yaw_stiffness"] or d["yaw_damping"]:
            raise InputError(f"{path}.longitudinal_dampers", "give either the rotational pair "
                             "yaw_stiffness/yaw_damping or longitudinal_dampers, not both")
        v, f = check_damper_curve(ld["velocities"], ld["forces"],
                                  f"{path}.longitudinal_dampers")
        ld = LongitudinalDampers(ld["series_stiffness"], ld["lateral_offset"], tuple(v),
                                 tuple(f))
    return InterCarType(name=name, **{**d, "longitudinal_dampers": ld})


def _parse_train(raw: Mapping[str, Any], source: str | None) -> Train:
    d = validate(raw, TRAIN_SCHEMA)
    comp = expand_composition(d["composition"], d["cars"])
    if len(comp) < MIN_CARS:
        raise ModelError(
            f"{source + ': ' if source else ''}composition has {len(comp)} car; an articulated "
            f"set needs at least {MIN_CARS} cars because the end running gears are steered by "
            "the relative angle of the two cars at that end (eq. 5.4)")
    for tname, t in d["cars"].items():
        for key, table in (("suspension", "suspensions"), ("running_gear", "running_gears")):
            if t[key] not in d[table]:
                raise InputError(f"cars.{tname}.{key}", f"got {t[key]!r}; defined {table}: "
                                 f"{', '.join(sorted(d[table]))}")
    if d["intercar"] not in d["intercar_types"]:
        raise InputError("intercar", f"got {d['intercar']!r}; defined intercar_types: "
                         f"{', '.join(sorted(d['intercar_types']))}")
    intercar = _intercar(d["intercar"], d["intercar_types"][d["intercar"]])
    cars = tuple(CarType(name=n, **d["cars"][n]) for n in comp)
    gears = {n: RunningGearType(name=n, **g) for n, g in d["running_gears"].items()}
    susp = {n: AirSpringType(name=n, **{**s, "nishimura": NishimuraAirSpring(**s["nishimura"])
                                        if s["nishimura"] else None})
            for n, s in d["suspensions"].items()}
    # Rodal j supports car j; the last rodal supports the last (leading) car as well.
    supported = tuple(list(range(len(cars))) + [len(cars) - 1])
    rodal_gears = tuple(gears[cars[k].running_gear] for k in supported)
    kinds = {g.wheels for g in rodal_gears}
    contact = _contact(d["contact"], kinds == {"solid"}, "contact")
    if len(kinds) > 1:
        raise InputError("running_gears", "mixing solid axles and independent wheels in one "
                         "train is not supported by the linear contact model")
    ends = {}
    for key in ("rear_end", "front_end"):
        e = EndRestraint(**d[key]) if d[key] else EndRestraint()
        if e.condition == "free" and any((e.lateral_stiffness, e.lateral_damping,
                                          e.yaw_stiffness, e.yaw_damping)):
            raise InputError(f"{key}.condition", "got 'free' with restraint values; set "
                             "condition = 'restrained' or remove the values")
        ends[key] = e
    opts = ModelOptions(**d["model"]) if d["model"] else ModelOptions()
    nl = nonlinear_data(d["nonlinear"], source)
    if nl.air_spring_model == "nishimura":
        for n, s in susp.items():
            if s.nishimura is None:
                raise InputError(f"suspensions.{n}.nishimura", "missing table; "
                                 "nonlinear.air_spring_model = 'nishimura' needs k1, k2, k3, c "
                                 "for every suspension type")
    return Train(nonlinear=nl, name=d["name"], cars=cars, running_gears=rodal_gears,
                 suspensions=tuple(susp[cars[k].suspension] for k in supported),
                 supported_car=supported, intercar=intercar,
                 contact=contact, rear_end=ends["rear_end"], front_end=ends["front_end"],
                 options=opts, source=source, raw=raw)
