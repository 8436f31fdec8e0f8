"""Assembly of a train or rig model from its description (docs/design.md §6).

A train is built by its vehicle builder from its topology (:mod:`raildyn.model.builders`:
bodies, markers, constraints eliminated once, elements from the registry
:mod:`raildyn.model.kinds`); this module chooses the builder and keeps the thesis's row
helpers (carbody yaw and pitch, guidance) that the nonlinear kernel packs. The assembled model
is immutable and holds the element list and the speed-split matrices of the linear model:

    M q̈ + (D0 + D1 / V + V G) q̇ + K q = 0        (eq. 5.61)

with D1 the creep damping (× V) and G the gyroscopic coupling of the spinning wheels (/ V).
"""

from __future__ import annotations

import numpy as np

from ..contact.linear import JolyGeometry, joly_geometry, kalker_linear_wheelset
from ..spec.train import Rig, Train
from ..spec.vehicles import Consist
from .builders.consist import assemble_consist
from .builders.talgo import assemble_talgo
from .coordinates import RigCoordinates, TrainCoordinates
from .elements import Element
from .linear_model import MIN_SPEED, Model, check_speed, finish_model
from .track_inputs import INPUT_CHANNELS, contact_inputs, track_rows

__all__ = ["Model", "assemble", "axle_loads", "guidance_rows", "finish_model",
           "INPUT_CHANNELS", "track_rows", "check_speed", "MIN_SPEED"]



def axle_loads(train: Train) -> np.ndarray:
    """Static vertical load on the wheels of each running gear, W_j [N].

    Car k rests on rodal k at its rear articulation; at its front it hangs on car k+1
    (which rests there on rodal k+1) or, for the leading car, rests on the last rodal. With the
    centre of mass midway between the articulations each end carries half the car, so
    W_j = m_r g + (m_{j−1} + m_j) g / 2, with the missing neighbour dropped at the ends.
    """
    g = train.options.gravity
    n = train.n_rodales
    w = np.array([gear.mass * g for gear in train.running_gears])
    for k, car in enumerate(train.cars):
        w[k] += 0.5 * car.mass * g
        w[k + 1] += 0.5 * car.mass * g
    assert w.shape == (n,)
    return w


def guidance_rows(coords: TrainCoordinates, lengths: np.ndarray) -> np.ndarray:
    """Rodal yaw ψ_j = Σ_k g_jk y_k from the guidance constraints, shape (N, ndof).

    Intermediate rodal (eq. 5.3): ψ_j = (β_{j−1} + β_j)/2, on the bisector of its two cars.
    End rodals (eq. 5.4, explicit form, docs/design.md §2): ψ_1 = (3/2)β_1 − (1/2)β_2 and
    ψ_N = (3/2)β_{N−1} − (1/2)β_{N−2}: half the relative angle of the two end cars with
    respect to its own car. β_k = (y_{k+1} − y_k)/a_k. The track offsets ψ0_j vanish on
    straight track.
    """
    n = coords.n_rodales
    beta = yaw_rows(coords, lengths)
    rows = np.zeros((n, coords.ndof))
    rows[0] = 1.5 * beta[0] - 0.5 * beta[1]
    rows[n - 1] = 1.5 * beta[n - 2] - 0.5 * beta[n - 3] if n >= 3 else beta[0]
    for j in range(1, n - 1):
        rows[j] = 0.5 * (beta[j - 1] + beta[j])
    return rows


def yaw_rows(coords: TrainCoordinates, lengths: np.ndarray) -> np.ndarray:
    """Carbody yaw β_k = (y_{k+1} − y_k)/a_k (eq. 5.2) as rows, shape (N−1, ndof)."""
    rows = np.zeros((coords.n_cars, coords.ndof))
    for k, a in enumerate(lengths):
        rows[k, coords.y(k + 1)] = 1.0 / a
        rows[k, coords.y(k)] = -1.0 / a
    return rows


def pitch_rows(coords: TrainCoordinates, lengths: np.ndarray) -> np.ndarray:
    """Carbody pitch ϕ_k = (z_k − z_{k+1})/a_k (eq. 5.1) as rows, shape (N−1, ndof)."""
    rows = np.zeros((coords.n_cars, coords.ndof))
    for k, a in enumerate(lengths):
        rows[k, coords.z(k)] = 1.0 / a
        rows[k, coords.z(k + 1)] = -1.0 / a
    return rows


def assemble(description: Train | Rig) -> Model:
    """Assemble the model of a train or rig description."""
    if isinstance(description, Rig):
        return _assemble_rig(description)
    if isinstance(description, Consist):     # bogie cars, Jakobs sets, power cars
        return assemble_consist(description)
    if not isinstance(description, Train):   # simplified lateral model, thesis §5.7
        from ..lateral.assembly import assemble_lateral
        return assemble_lateral(description)
    return assemble_talgo(description)


def _wheelset_body(name: str, J: np.ndarray, mass: float, roll: float, yaw: float,
                   spin: float, r0: float, index: int, who: str,
                   E: np.ndarray | None = None) -> Element:
    """Running-gear body with local (u, θ, ψ); the wheels spin at V/r0 about y.

    The gyroscopic coupling of the spinning wheels (angular momentum Iy V/r0 along y) adds
    −Iy (V/r0) ψ̇ to the roll equation and +Iy (V/r0) θ̇ to the yaw equation.
    """
    gyro = np.zeros((3, 3))
    gyro[1, 2] = -spin / r0
    gyro[2, 1] = spin / r0
    return Element(name=name, kind="body", J=J, local=("u", "theta", "psi"),
                   local_units=("m", "rad", "rad"),
                   categories=(f"{who} lateral", f"{who} lateral", f"{who} yaw"),
                   mass=np.diag([mass, roll, yaw]), damping_times_speed=gyro, index=index, E=E)


def _contact_element(name: str, J: np.ndarray, description, load: float,
                     geometry: JolyGeometry, solid: bool, index: int,
                     inputs: dict | None = None) -> Element:
    c = description.contact
    K, DV = kalker_linear_wheelset(geometry, c.e0, c.r0, c.gamma0,
                                   c.f11 if solid else 0.0, c.f22, c.f23, c.f33, load)
    return Element(name=name, kind="contact", J=J, local=("u", "psi"), local_units=("m", "rad"),
                   stiffness=K, damping_over_speed=DV, index=index, **(inputs or {}))


def _assemble_rig(rig: Rig) -> Model:
    c = rig.contact
    geo = joly_geometry(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    J_body = np.array([[1.0, 0.0], [geo.roll_slope, 0.0], [0.0, 1.0]])
    tr = track_rows(0, 1, geo, c.e0, c.r0)
    elements = [
        _wheelset_body("wheelset", J_body, rig.mass, rig.roll_inertia, rig.yaw_inertia,
                       rig.spin_inertia, c.r0, 0, "wheelset",
                       E=np.array([np.zeros(3), tr["theta"], np.zeros(3)])),
        _contact_element("wheel-rail contact", np.eye(2), rig, rig.axle_load, geo,
                         rig.wheels == "solid", 0, contact_inputs(tr, rig.axle_load)),
        Element(name="rig springs", kind="rig", J=np.eye(2), local=("u", "psi"),
                local_units=("m", "rad"),
                stiffness=np.diag([rig.lateral_stiffness, rig.yaw_stiffness]),
                damping=np.diag([rig.lateral_damping, rig.yaw_damping])),
    ]
    return finish_model(rig, tuple(RigCoordinates().names()), elements,
                   np.array([rig.axle_load]), geo, is_rig=True)
