"""Assembly of the lateral model (§5.7) into the common :class:`~raildyn.model.assembly.Model`.

Coordinates q = [y_1 … y_N]: lateral displacements of the articulations E_j [m]. Car k:
lateral displacement of its centre (y_k + y_{k+1})/2, yaw β_k = (y_{k+1} − y_k)/a_k (eq. 5.2).
Running gears fixed (u_j = ψ_j = 0). Elements:

* car k — mass m_k on its lateral motion, Iz_k on its yaw;
* air springs of rodal j under car k = supported_car[j] — two springs at ±b/2: lateral
  2·ky and 2·cy on y_j, longitudinal kx, cx at ±b/2 strained by ∓(b/2)·β_k, i.e. a yaw stiffness
  2·kx·(b/2)² and yaw damping 2·cx·(b/2)² on β_k;
* dampers of joint j (between cars j−1 and j) — two rigid-front dampers at ±d/2 stroked by
  ±(d/2)(β_j − β_{j−1}); linearised (first slope c0 of the curve) they are a rotational Maxwell
  element k_rot = 2·ks·(d/2)², c_rot = 2·c0·(d/2)² in series (internal state: the rotation
  s_j of the damper pair, the damper stroke divided by d/2).

The nonlinear curve is used by :func:`raildyn.lateral.lateral_response`.
"""

from __future__ import annotations

import numpy as np

from ..model.linear_model import Model, finish_model
from ..model.elements import Element
from .spec import LateralTrain

__all__ = ["assemble_lateral", "yaw_rows_lateral", "joint_rows"]


def yaw_rows_lateral(train: LateralTrain) -> np.ndarray:
    """β_k = (y_{k+1} − y_k)/a_k as rows, shape (N−1, N)."""
    n = train.n_rodales
    rows = np.zeros((n - 1, n))
    for k, car in enumerate(train.cars):
        rows[k, k + 1], rows[k, k] = 1.0 / car.length, -1.0 / car.length
    return rows


def joint_rows(train: LateralTrain) -> np.ndarray:
    """Relative yaw β_j − β_{j−1} at the inner joints E_2 … E_{N−1}, shape (N−2, N)."""
    beta = yaw_rows_lateral(train)
    return beta[1:] - beta[:-1]


def assemble_lateral(train: LateralTrain) -> Model:
    """The linear lateral model: elements, M, K, D0 and the series-element matrices."""
    from ..model.laws import damper_curve_slope
    n = train.n_rodales
    beta = yaw_rows_lateral(train)
    elements: list[Element] = []
    for k, car in enumerate(train.cars):
        J = np.zeros((2, n))
        J[0, k] = J[0, k + 1] = 0.5
        J[1] = beta[k]
        elements.append(Element(name=f"car {k + 1}", kind="body", J=J, local=("lateral", "yaw"),
                                local_units=("m", "rad"), categories=("car lateral", "car yaw"),
                                mass=np.diag([car.mass, car.yaw_inertia]), index=k))
    a = train.air_springs
    half_b2 = (a.spacing / 2.0) ** 2
    for j in range(n):
        k = train.supported_car[j]
        J = np.zeros((2, n))
        J[0, j] = 1.0
        J[1] = beta[k]
        elements.append(Element(
            name=f"air springs {j + 1}", kind="suspension", J=J,
            local=("lateral", "yaw"), local_units=("m", "rad"),
            stiffness=np.diag([2 * a.lateral_stiffness, 2 * a.longitudinal_stiffness * half_b2]),
            damping=np.diag([2 * a.lateral_damping, 2 * a.longitudinal_damping * half_b2]),
            index=j))
    dm = train.dampers
    c0 = damper_curve_slope(np.array(dm.velocities), np.array(dm.forces))
    half_d2 = (dm.spacing / 2.0) ** 2
    rel = joint_rows(train)
    for j in range(1, n - 1):
        elements.append(Element(
            name=f"longitudinal dampers {j + 1}", kind="intercar", J=rel[j - 1][None, :].copy(),
            local=("relative yaw",), local_units=("rad",),
            series_stiffness=np.array([2 * dm.series_stiffness * half_d2]),
            series_damping=np.array([2 * c0 * half_d2]), index=j))
    g = train.gravity
    loads = np.zeros(n)
    for k, car in enumerate(train.cars):
        loads[k] += 0.5 * car.mass * g
        loads[k + 1] += 0.5 * car.mass * g
    return finish_model(train, tuple(f"y{j + 1}" for j in range(n)), elements, loads, None,
                   notes=("simplified lateral model (thesis §5.7): articulation lateral "
                          "displacements only, running gears fixed, damper curve linearised "
                          f"with its first slope c0 = {c0:.4g} N*s/m",))
