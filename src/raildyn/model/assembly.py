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

from ..spec.train import Rig, Train
from ..spec.vehicles import Consist
from .builders.consist import assemble_consist
from .builders.rig import assemble_rig
from .builders.talgo import assemble_talgo
from .coordinates import TrainCoordinates
from .linear_model import MIN_SPEED, Model, check_speed, finish_model
from .track_inputs import INPUT_CHANNELS, track_rows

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
        return assemble_rig(description)
    if isinstance(description, Consist):     # bogie cars, Jakobs sets, power cars
        return assemble_consist(description)
    if not isinstance(description, Train):   # simplified lateral model, thesis §5.7
        from ..lateral.assembly import assemble_lateral
        return assemble_lateral(description)
    return assemble_talgo(description)
