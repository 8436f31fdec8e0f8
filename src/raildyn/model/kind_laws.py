"""Compiled force laws of the element kinds (:mod:`raildyn.model.kinds`), one per ``law`` name.

Each registered kind names its law (``ElementKind.law``); the topology kernel
(:mod:`raildyn.simulation.topology_kernel`) calls :func:`element_law` with the law's number
(:data:`LAW_IDS`), the element's local deflections d and rates ḋ (the rows of its linear
element, ``docs/architecture.md``), its parameters (:func:`law_parameters`, in the order of
:data:`LAW_PARAMETERS`) and its internal states. The law writes the local forces f (the force
on body a is −f along each local coordinate, ``d = r_a − r_b``) and the internal-state rates.

The linear matrices a kind's ``build`` returns are the Jacobians of these laws at rest
(``d = ḋ = 0``; tests/unit/test_topology_kernel.py checks it kind by kind):

* ``linear`` (spring_damper, coupler, rotational_spring_damper, anti_roll_bar,
  track_restraint): f_i = k_i d_i + c_i ḋ_i (diagonal local matrices).
* ``air_spring_pair``: the two springs of one pair lumped on (lateral, vertical, roll):
  f = (2 k_y d_y + 2 d_y ḋ_y, 2 k_z d_z + 2 c_z ḋ_z, 2 c² (k_z Δφ + c_z Δφ̇)) (thesis §5.4.2;
  the Nishimura law is not on this kernel yet).
* ``series_damper`` / ``rotational_series_damper``: a spring k_s in series with a damper
  (Maxwell element, thesis §5.4.2), internal state σ the damper's stroke:
  f = k_s (d − σ), σ̇ = v(f) with v the inverse of the damper's force–velocity curve: slope c
  up to the blow-off force F_b, slope c_b beyond (:func:`blow_off_velocity`); without
  blow-off (F_b = 0) σ̇ = f / c. Linear limit: c σ̇ = k_s (d − σ), the linear element's.
* ``bump_stop``: f = k (|d| − g) sign d for |d| > g, else 0 (clearance g ≥ 0; g = 0 is the
  linear spring k).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = [
    "LAW_IDS",
    "LAW_PARAMETERS",
    "LAW_STATES",
    "blow_off_velocity",
    "element_law",
    "law_parameters",
]

LAW_IDS = {"linear": 0, "air_spring_pair": 1, "series_damper": 2,
           "rotational_series_damper": 3, "bump_stop": 4}
"""Kernel number of each compiled law (``ElementKind.law``); ``wheel_rail_contact`` is the
kernel's own contact code."""

LAW_PARAMETERS = {
    "linear": "k_1, c_1, k_2, c_2, … per local coordinate [N/m or N·m/rad, N·s/m or N·m·s/rad]",
    "air_spring_pair": "2 k_y, 2 d_y, 2 k_z, 2 d_z, 2 c² k_z, 2 c² d_z (lumped pair)",
    "series_damper": "k_s [N/m], c [N·s/m], F_b [N], c_b [N·s/m]",
    "rotational_series_damper": "2 k_s d², 2 c d² (torsional, no blow-off)",
    "bump_stop": "k [N/m], clearance g [m]",
}

LAW_STATES = {"linear": 0, "air_spring_pair": 0, "series_damper": 1,
              "rotational_series_damper": 1, "bump_stop": 0}
"""Internal states per element of each law."""


def law_parameters(element, params: dict, law: str) -> np.ndarray:
    """The flat parameter vector of one element (of :mod:`raildyn.model.elements`) for its law.

    ``params`` are the connection's validated parameters (its kind's fields)."""
    m = len(element.local)
    if law in ("linear", "air_spring_pair"):
        K = element.stiffness if element.stiffness is not None else np.zeros((m, m))
        C = element.damping if element.damping is not None else np.zeros((m, m))
        if np.any(K - np.diag(np.diag(K))) or np.any(C - np.diag(np.diag(C))):
            raise ValueError(f"element {element.name!r}: the compiled law 'linear' takes "
                             "diagonal local matrices")
        return np.ravel(np.column_stack([np.diag(K), np.diag(C)]))
    if law == "series_damper":
        return np.array([params["series_stiffness"], params["damping"],
                         params.get("blow_off_force", 0.0), params.get("blow_off_damping", 0.0)])
    if law == "rotational_series_damper":
        return np.array([element.series_stiffness[0], element.series_damping[0], 0.0, 0.0])
    if law == "bump_stop":
        return np.array([params["stiffness"], params["clearance"]])
    raise ValueError(f"no compiled law {law!r}")


@numba.njit(cache=True, inline="always")
def blow_off_velocity(force, c, f_b, c_b):
    """Stroke velocity [m/s] of a damper carrying ``force`` [N]: slope c [N·s/m] up to the
    blow-off force f_b [N], slope c_b beyond (odd in the force); f_b = 0: no blow-off
    (the inverse of the two-segment force–velocity curve of :mod:`raildyn.model.laws`)."""
    a = abs(force)
    if f_b <= 0.0 or a <= f_b or c_b <= 0.0:
        v = a / c
    else:
        v = f_b / c + (a - f_b) / c_b
    return v if force >= 0.0 else -v


@numba.njit(cache=True)
def element_law(law, d, dd, m, par, p0, s, s0, f, sdot):
    """Local forces ``f[:m]`` and internal-state rates ``sdot[s0:]`` of one element.

    Parameters
    ----------
    law : int
        :data:`LAW_IDS`.
    d, dd : ndarray
        Local deflections and rates (first ``m`` entries) [m or rad, m/s or rad/s].
    par : ndarray
        All elements' parameters; this element's from ``p0`` (:data:`LAW_PARAMETERS`).
    s, sdot : ndarray
        Internal states and their rates; this element's from ``s0``.
    """
    if law == 0 or law == 1:
        for i in range(m):
            f[i] = par[p0 + 2 * i] * d[i] + par[p0 + 2 * i + 1] * dd[i]
    elif law == 2 or law == 3:
        F = par[p0] * (d[0] - s[s0])
        f[0] = F
        sdot[s0] = blow_off_velocity(F, par[p0 + 1], par[p0 + 2], par[p0 + 3])
    elif law == 4:
        k = par[p0]
        g = par[p0 + 1]
        a = abs(d[0]) - g
        f[0] = 0.0 if a <= 0.0 else math.copysign(k * a, d[0])
