"""Description of the simplified lateral model (§5.7): TOML → :class:`LateralTrain`.

A file is a lateral-model file when it has a top-level ``[lateral_model]`` table::

    name = "..."
    composition = ["end", "intermediate*11", "end"]      # rear car first, as a train file
    [cars.end]            mass, yaw_inertia, length
    [lateral_model.air_springs]
    longitudinal_stiffness = 1.2e5    # kx per air spring [N/m]
    lateral_stiffness = 1.2e5         # ky per air spring [N/m]
    longitudinal_damping = 1.0e4      # cx per air spring [N*s/m]
    lateral_damping = 1.0e4           # cy per air spring [N*s/m]
    spacing = 2.0                     # b: lateral distance between the two air springs [m]
    [lateral_model.dampers]           # two rigid-front longitudinal dampers per joint
    series_stiffness = 5.0e6          # ks [N/m]
    spacing = 2.6                     # d: lateral distance between the two dampers [m]
    velocities = [0.0, 0.01, ...]     # curve [m/s], odd-symmetric
    forces = [0.0, 15.0e3, ...]       # [N]

Conventions as the train file: car j spans articulation E_j → E_{j+1} (E_{j+1} ahead), rodal j
at E_j supports car j, the last rodal supports the leading car.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from ..errors import InputError, ModelError
from ..spec.composition import expand_composition
from ..spec.schema import Field, ListOf, MapOf, Table, validate

__all__ = ["LateralTrain", "LateralCar", "HorizontalAirSprings", "LongitudinalDamperPair",
           "parse_lateral", "LATERAL_SCHEMA", "NOMINAL_HALF_GAUGE"]

# Half distance between the nominal contact points of standard gauge [m]; only used to draw
# the fixed running gears (the lateral model has no wheel-rail contact).
NOMINAL_HALF_GAUGE = 0.75

_pos = dict(minimum=0.0, exclusive_minimum=True)
_nonneg = dict(minimum=0.0)

LATERAL_SCHEMA = Table({
    "name": Field("str", "", "a name for reports", default="lateral model"),
    "composition": ListOf(Field("str", "", "car type name, or 'name*count'"),
                          doc="car types from the rear car to the leading car"),
    "cars": MapOf(Table({
        "mass": Field("float", "kg", "carbody mass", **_pos),
        "yaw_inertia": Field("float", "kg*m^2", "Iz about the carbody centre of mass", **_pos),
        "length": Field("float", "m", "distance between its two articulations a_j",
                        minimum=1.0, maximum=60.0),
    }, doc="a carbody type (plan motions only)"), doc="car types"),
    "lateral_model": Table({
        "air_springs": Table({
            "longitudinal_stiffness": Field("float", "N/m", "kx of one air spring", **_nonneg),
            "lateral_stiffness": Field("float", "N/m", "ky of one air spring", **_nonneg),
            "longitudinal_damping": Field("float", "N*s/m", "cx of one air spring", **_nonneg),
            "lateral_damping": Field("float", "N*s/m", "cy of one air spring", **_nonneg),
            "spacing": Field("float", "m", "b: lateral distance between the centres of the "
                             "two air springs of a running gear", minimum=0.2, maximum=5.0),
        }, doc="air springs in the horizontal plane, two per running gear (§5.4.2)"),
        "dampers": Table({
            "series_stiffness": Field("float", "N/m", "ks of one damper", **_pos),
            "spacing": Field("float", "m", "d: lateral distance between the two dampers of a "
                             "joint", minimum=0.2, maximum=5.0),
            "velocities": Field("floats", "m/s", "curve points, from 0, increasing",
                                minimum=0.0),
            "forces": Field("floats", "N", "curve points, from 0, increasing", minimum=0.0),
        }, doc="rigid-front longitudinal dampers, two per joint: ks in series with the curve"),
    }, doc="the simplified lateral-dynamics model (§5.7)"),
})


@dataclass(frozen=True)
class LateralCar:
    name: str
    mass: float
    yaw_inertia: float
    length: float

    @property
    def cg_height(self) -> float:
        """0: the model is planar (kept so drawings of a train apply)."""
        return 0.0


@dataclass(frozen=True)
class HorizontalAirSprings:
    """Two air springs per running gear at ±b/2 (per-spring values)."""

    longitudinal_stiffness: float
    lateral_stiffness: float
    longitudinal_damping: float
    lateral_damping: float
    spacing: float


@dataclass(frozen=True)
class LongitudinalDamperPair:
    """Two rigid-front dampers per joint at ±d/2: series stiffness ks + force–velocity curve."""

    series_stiffness: float
    spacing: float
    velocities: tuple[float, ...]
    forces: tuple[float, ...]


@dataclass(frozen=True)
class FixedRunningGear:
    """A running gear of the lateral model: held fixed (no coordinates, no contact)."""

    wheels: str = "fixed"


@dataclass(frozen=True)
class NominalContact:
    """Only the half distance between the nominal contact points, for drawings [m]."""

    e0: float = NOMINAL_HALF_GAUGE


@dataclass(frozen=True)
class LateralTrain:
    """A validated lateral-model description (§5.7). ``cars`` runs from the rear car."""

    name: str
    cars: tuple[LateralCar, ...]
    air_springs: HorizontalAirSprings
    dampers: LongitudinalDamperPair
    supported_car: tuple[int, ...]
    gravity: float = 9.81
    source: str | None = None
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_cars(self) -> int:
        return len(self.cars)

    @property
    def n_rodales(self) -> int:
        return len(self.cars) + 1

    @property
    def running_gears(self) -> tuple[FixedRunningGear, ...]:
        return tuple(FixedRunningGear() for _ in range(self.n_rodales))

    @property
    def contact(self) -> NominalContact:
        return NominalContact()


def parse_lateral(raw: Mapping[str, Any], source: str | None = None) -> LateralTrain:
    """Validate raw TOML data (overrides already applied) into a :class:`LateralTrain`."""
    from ..model.laws import check_damper_curve
    import numpy as np
    d = validate(raw, LATERAL_SCHEMA)
    comp = expand_composition(d["composition"], d["cars"])
    if len(comp) < 3:
        raise ModelError(f"{source + ': ' if source else ''}composition has {len(comp)} car(s);"
                         " the lateral model needs at least 3 cars (at least one joint with "
                         "dampers between two others)")
    lm = d["lateral_model"]
    dm = lm["dampers"]
    v, f = check_damper_curve(dm["velocities"], dm["forces"], "lateral_model.dampers")
    if np.any(np.diff(f) <= 0):
        raise InputError("lateral_model.dampers.forces", "must increase strictly with velocity:"
                         " the series model needs the inverse of the damper curve")
    cars = tuple(LateralCar(name=n, **d["cars"][n]) for n in comp)
    return LateralTrain(
        name=d["name"], cars=cars, air_springs=HorizontalAirSprings(**lm["air_springs"]),
        dampers=LongitudinalDamperPair(dm["series_stiffness"], dm["spacing"], tuple(v),
                                       tuple(f)),
        supported_car=tuple(list(range(len(cars))) + [len(cars) - 1]),
        source=source, raw=raw)
