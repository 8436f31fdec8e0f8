"""The assembled linear model: its matrices and the sum of the elements into them
(docs/design.md §6).

    M q̈ + (D0 + D1 / V + V G) q̇ + K q = 0        (eq. 5.61)

with D1 the creep damping (× V) and G the gyroscopic coupling of the spinning wheels (/ V).
Every vehicle kind ends here: its builder (:mod:`raildyn.model.builders`) turns the topology
into elements, :func:`finish_model` sums them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..contact.linear import JolyGeometry
from ..errors import InputError
from .elements import Element

__all__ = ["Model", "check_speed", "MIN_SPEED", "finish_model", "UNSTABLE_SIGMA"]


@dataclass(frozen=True, eq=False)
class Model:
    """An assembled model: elements and the matrices of its linearisation on straight track.

    Attributes
    ----------
    description : Train, Rig or another vehicle description
    coordinate_names : tuple of str
    elements : tuple of Element
    M, K, D0, D1, G : ndarray (n, n)
        Mass [kg…], stiffness [N/m…], speed-independent damping [N·s/m…], creep damping × V,
        gyroscopic damping / V.
    Sf, Sq, Ss : ndarray (n, ni), (ni, n), (ni, ni)
        Internal states s of series (Maxwell) elements: generalised force ``+Sf s`` and
        ``ṡ = Sq q + Ss s``. ``ni = 0`` when no element has internal states.
    axle_loads : ndarray (n_rodales,)
        Static vertical load on each running gear's wheels W_j [N].
    geometry : JolyGeometry
    reduction : raildyn.model.topology.Reduction or None
        The topology and its constraint elimination (models built from a topology).
    """

    description: object
    coordinate_names: tuple[str, ...]
    elements: tuple[Element, ...]
    M: np.ndarray
    K: np.ndarray
    D0: np.ndarray
    D1: np.ndarray
    G: np.ndarray
    Sf: np.ndarray
    Sq: np.ndarray
    Ss: np.ndarray
    axle_loads: np.ndarray
    geometry: JolyGeometry
    is_rig: bool = False
    notes: tuple[str, ...] = field(default_factory=tuple)
    reduction: object = None

    @property
    def ndof(self) -> int:
        return len(self.coordinate_names)

    @property
    def n_internal(self) -> int:
        """Internal states of series elements."""
        return self.Ss.shape[0]

    @property
    def n_states(self) -> int:
        """States of the first-order system: 2·ndof plus the internal states."""
        return 2 * self.ndof + self.n_internal

    def damping(self, speed: float) -> np.ndarray:
        """D(V) = D0 + D1/V + V G [N·s/m…] at speed V [m/s] (V > 0)."""
        check_speed(speed)
        return self.D0 + self.D1 / speed + speed * self.G

    def bodies(self) -> tuple[Element, ...]:
        return tuple(e for e in self.elements if e.mass is not None)

    @cached_property
    def body_rows(self) -> tuple[np.ndarray, np.ndarray, tuple[tuple[Element, int], ...]]:
        """The body elements' local coordinates stacked, for the modal analysis's energy
        shares and motions (one product ``J @ shapes`` gives every body's motion in every
        mode): ``(J (rows, ndof), mass (rows,) [kg, kg·m²], ((element, local index), …))``
        in the order of :meth:`bodies`."""
        bodies = self.bodies()
        if not bodies:
            return np.zeros((0, self.ndof)), np.zeros(0), ()
        J = np.vstack([e.J for e in bodies])
        mass = np.concatenate([np.diag(e.mass) for e in bodies])
        return J, mass, tuple((e, li) for e in bodies for li in range(e.J.shape[0]))


def check_speed(speed: float, name: str = "speed") -> float:
    try:
        v = float(speed)
    except (TypeError, ValueError):
        raise InputError(name, f"got {speed!r}; expected a speed in m/s") from None
    if not np.isfinite(v):
        raise InputError(name, f"got {v!r}; expected a finite speed in m/s, > 0 and at most "
                         "200 m/s")
    if v <= 0.0:
        raise InputError(name, f"got {v!r}; the linear creep model needs a speed > 0 m/s "
                         "(creep damping scales with 1/V)")
    if v > 200.0:
        raise InputError(name, f"got {v!r} m/s; expected at most 200 m/s (720 km/h)")
    if v < MIN_SPEED:
        raise InputError(name, f"got {v!r} m/s; the linear creep model needs at least "
                         f"{MIN_SPEED:g} m/s (its creep damping D1/V grows without bound as "
                         "V → 0)")
    return v


#: σ above this counts as unstable [1/s]: eigenvalue round-off of a 100-state model is ~1e-12
#: (an undamped mode, such as the Cooperrider bogies' pitch, has σ ≈ ±1e-15).
UNSTABLE_SIGMA = 1e-9

# Slowest speed of the linear model [m/s]: below it D1/V swamps the other terms by many orders
# of magnitude and the eigenvalues are round-off (1e-300 m/s gave 1e+280 1/s, silently).
MIN_SPEED = 0.1



def _summed(index: list, values: list, nd: int) -> np.ndarray:
    """The dense (nd, nd) sum of the blocks' values at their flat indices, in order (as
    ``np.bincount``). Added into fresh zeros: only the memory pages that hold an entry are
    written (a long train's matrices are banded; a full pass over nd² entries per matrix was
    the assembly's largest cost at 400 cars)."""
    out = np.zeros(nd * nd)
    if index:
        np.add.at(out, np.concatenate(index), np.concatenate(values))
    return out.reshape(nd, nd)


def finish_model(description, names, elements, loads, geo, is_rig=False, notes=(),
                 reduction=None) -> Model:
    """Sum the elements' local matrices into the model's (the last step of every assembly,
    shared by the train, rig and lateral models)."""
    nd = len(names)
    keys = (("M", "mass"), ("K", "stiffness"), ("D0", "damping"),
            ("D1", "damping_over_speed"), ("G", "damping_times_speed"))
    # each element adds only its own few columns (linear in the cars): collect the blocks'
    # flat indices and values, sum them once per matrix
    index = {key: [] for key, _ in keys}
    values = {key: [] for key, _ in keys}
    for e in elements:
        cols = e.columns
        jc = e.J[:, cols]
        flat = (cols[:, None] * nd + cols[None, :]).ravel()
        for key, attr in keys:
            local = getattr(e, attr)
            if local is not None:
                index[key].append(flat)
                values[key].append((jc.T @ local @ jc).ravel())
    mats = {key: _summed(index[key], values[key], nd) for key, _ in keys}
    ni = sum(e.n_internal for e in elements)
    mats["Sf"], mats["Sq"], mats["Ss"] = np.zeros((nd, ni)), np.zeros((ni, nd)), np.zeros((ni, ni))
    i = 0
    for e in elements:
        m = e.n_internal
        if m:
            ks, rate = e.series_stiffness, e.series_stiffness / e.series_damping
            cols, block = e.project_compact(np.diag(ks))
            mats["K"][np.ix_(cols, cols)] += block
            mats["Sf"][cols, i:i + m] = e.J[:, cols].T * ks[None, :]
            mats["Sq"][i:i + m] = rate[:, None] * e.J
            mats["Ss"][i:i + m, i:i + m] = -np.diag(rate)
            i += m
    for a in mats.values():
        a.setflags(write=False)
    return Model(description=description, coordinate_names=names, elements=tuple(elements),
                 axle_loads=loads, geometry=geo, is_rig=is_rig, notes=tuple(notes),
                 reduction=reduction, **mats)
