"""Model elements: each maps the independent coordinates to its own local coordinates and
carries the laws that act there.

On straight track the maps are linear: local = J q (the natural-coordinate kinematics of §5.2
are linear in the small rotations). A body contributes ``Jᵀ M J`` to the mass matrix, a force
element ``Jᵀ f(J q, J q̇)``; for the linear laws used here that is ``Jᵀ K J`` and ``Jᵀ D J``.
Speed-dependent damping is split by its power of the speed V so that a sweep over V rebuilds
nothing: creep damping scales with 1/V, the gyroscopic coupling of spinning wheels with V.

Track input. An element that sees the track irregularities r (the channels under every
running gear, ``docs/linear_response.md``) has local = J q + E r + E_slope r', with r' = ṙ/V
the spatial slope of the input; its damping laws act on the local velocity J q̇ + E_rate ṙ
(E_rate defaults to the time derivative of the displacement map when there is no slope term),
and ``F`` adds a local force −F r that is not a stiffness on a local displacement (the weight
component on a canted track). :func:`raildyn.linear.statespace.input_matrices` projects these
maps for every element kind in one place.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["Element"]


@dataclass(frozen=True, eq=False)
class Element:
    """One body or force element of the model.

    Attributes
    ----------
    name : str
        e.g. ``"car 3"``, ``"air springs 2"``.
    kind : str
        ``"body"``, ``"suspension"``, ``"intercar"``, ``"contact"``, ``"end"``, ``"rig"``.
    J : ndarray (m, ndof)
        Local coordinates = J q.
    local : tuple of str
        Names of the local coordinates (with units in ``local_units``).
    categories : tuple of str
        Motion category of each local coordinate (bodies only; used to label modes).
    mass, stiffness, damping : ndarray (m, m) or None
        Local matrices [kg / kg·m², N/m…, N·s/m…].
    damping_over_speed : ndarray (m, m) or None
        Local damping multiplied by V (creep): contributes ``Jᵀ (Dv / V) J``.
    damping_times_speed : ndarray (m, m) or None
        Local damping divided by V (gyroscopic): contributes ``Jᵀ (V Dg) J``.
    series_stiffness, series_damping : ndarray (m,) or None
        A spring ks in series with a damper c on each local coordinate (Maxwell element,
        e.g. a rigid-front damper with its mounts). Each adds one internal state s, the
        damper's stroke: force f = ks (d − s) with d = J q, and c ṡ = ks (d − s).
    index : int
        Car, rodal or joint number (0-based) the element belongs to.
    E, E_slope, E_rate, F : ndarray (m, n_r) or None
        Track-input maps over the model's input vector r (module docstring) [local unit per
        m of input; ``E_slope`` per rad of input slope; ``F`` in N… per m]. None: the element
        does not see the track.
    """

    name: str
    kind: str
    J: np.ndarray
    local: tuple[str, ...]
    local_units: tuple[str, ...]
    categories: tuple[str, ...] = ()
    mass: np.ndarray | None = None
    stiffness: np.ndarray | None = None
    damping: np.ndarray | None = None
    damping_over_speed: np.ndarray | None = None
    damping_times_speed: np.ndarray | None = None
    series_stiffness: np.ndarray | None = None
    series_damping: np.ndarray | None = None
    index: int = 0
    E: np.ndarray | None = None
    E_slope: np.ndarray | None = None
    E_rate: np.ndarray | None = None
    F: np.ndarray | None = None

    def __post_init__(self):
        m = self.J.shape[0]
        for attr in ("mass", "stiffness", "damping", "damping_over_speed",
                     "damping_times_speed"):
            a = getattr(self, attr)
            if a is not None and a.shape != (m, m):
                raise ValueError(f"{self.name}: {attr} has shape {a.shape}, expected {(m, m)}")
        if (self.series_stiffness is None) != (self.series_damping is None):
            raise ValueError(f"{self.name}: series stiffness and damping go together")
        if self.series_stiffness is not None and (
                self.series_stiffness.shape != (m,) or np.any(self.series_damping <= 0)):
            raise ValueError(f"{self.name}: series element needs (m,) arrays and damping > 0")
        for attr in ("E", "E_slope", "E_rate", "F"):
            a = getattr(self, attr)
            if a is not None:
                if a.ndim != 2 or a.shape[0] != m:
                    raise ValueError(f"{self.name}: {attr} has shape {a.shape}, expected "
                                     f"({m}, n_inputs)")
                a.setflags(write=False)
        if self.E_slope is not None and self.E_rate is None:
            raise ValueError(f"{self.name}: an input slope map needs an explicit E_rate")
        if self.mass is not None and (self.E_slope is not None or self.F is not None):
            raise ValueError(f"{self.name}: a body takes only a displacement input map E")
        self.J.setflags(write=False)

    @property
    def has_input(self) -> bool:
        """True when the element sees the track irregularities."""
        return any(getattr(self, a) is not None for a in ("E", "E_slope", "E_rate", "F"))

    def input_rate_map(self) -> np.ndarray | None:
        """Map of ṙ into the local velocity the damping laws see (E_rate, else E)."""
        return self.E_rate if self.E_rate is not None else self.E

    @property
    def n_internal(self) -> int:
        return 0 if self.series_stiffness is None else self.J.shape[0]

    def project(self, local_matrix: np.ndarray) -> np.ndarray:
        """``Jᵀ A J``: a local matrix in the independent coordinates."""
        return self.J.T @ local_matrix @ self.J

    @cached_property
    def columns(self) -> np.ndarray:
        """Indices of the independent coordinates the element depends on (the nonzero columns
        of J): an element touches a few neighbouring coordinates whatever the train's size."""
        return np.flatnonzero((self.J != 0.0).any(axis=0))

    def project_compact(self, local_matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``Jᵀ A J`` restricted to :attr:`columns`: ``(columns, block)`` with
        ``project(A)[ix_(columns, columns)] == block`` and zeros elsewhere. Summing the blocks
        keeps the assembly linear in the model size (the full product is O(ndof²) per
        element)."""
        cols = self.columns
        jc = self.J[:, cols]
        return cols, jc.T @ local_matrix @ jc
