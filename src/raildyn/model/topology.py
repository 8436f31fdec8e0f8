"""The topology layer: a train as bodies, markers, force elements and constraints.

A train of any shape — a Talgo set of single-axle running gears, a car on two bogies, a set on
Jakobs bogies, power cars coupled to an articulated set — is described here the same way
(``docs/architecture.md``, "Topology"):

* **bodies**: rigid bodies with small motions in the track frame. Each has up to five degrees
  of freedom of its reference point (:data:`BODY_DOFS`: lateral y, vertical z [m], roll φ
  about x, pitch χ about y, yaw ψ about z [rad]; the longitudinal motion is not modelled, the
  train runs at constant speed), a mass and principal inertias about the reference point
  (the centre of mass), and named **markers**: points fixed in the body.
* **constraints**: linear equations among the bodies' degrees of freedom and the track inputs,
  ``Σ c_i q_i = row · r`` — a spherical articulation between two carbodies, the Talgo guidance
  linkage, a wheelset's roll and vertical from the rigid contact.
* **coordinates**: the independent coordinates, each a linear function of the bodies' degrees
  of freedom (a body's own lateral displacement, or the lateral displacement of an
  articulation point — the natural coordinates of the thesis, §5.2).
* **connections**: force elements between two markers (or a marker and the track), of a kind
  registered in :mod:`raildyn.model.kinds` that turns marker kinematics into its local
  coordinates and laws.

:func:`eliminate` solves the constraints once: with the constraint rows C and the coordinate
rows S, ``[C; S] b = [C_r r; q]`` gives every degree of freedom b of every body as
``b = T q + T_r r``. An element whose local coordinates are rows L over b (and L_r over r)
then has ``J = L T`` and ``E = L T_r + L_r`` — the kinematic maps of
:class:`raildyn.model.elements.Element`, computed from markers, never written per element.

Small-rotation kinematics of a marker at p = (p_x, p_y, p_z) from the body's reference point
(x forward, y left, z up; ``docs/nomenclature.md``)::

    d_x = χ p_z − ψ p_y
    d_y = y + ψ p_x − φ p_z
    d_z = z + φ p_y − χ p_x

(the linear part of the rotation T = [[1, −ψ, χ], [ψ, 1, −φ], [−χ, φ, 1]], thesis §5.2).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from ..errors import InputError, ModelError
from ..threads import single_blas_thread

__all__ = ["BODY_DOFS", "Marker", "Body", "Connection", "Constraint", "Coordinate",
           "Topology", "Reduction", "eliminate", "cant_row", "point_terms", "spherical_joint",
           "TRACK", "FRAME"]

#: Degrees of freedom of a body's reference point, in this order everywhere.
BODY_DOFS = ("y", "z", "roll", "pitch", "yaw")
_DOF = {d: i for i, d in enumerate(BODY_DOFS)}

#: Name standing for the track (the ground that moves with the irregularities) in a connection.
TRACK = "track"
#: Name standing for a fixed frame (a test rig's; it does not follow the track).
FRAME = "frame"


@dataclass(frozen=True)
class Marker:
    """A point fixed in a body.

    Parameters
    ----------
    name : str
    x, y, z : float
        Position from the body's reference point [m] (x forward, y left, z up).
    roll : {"body", "track"}
        ``"track"``: the marker rolls with the track's cant under the body's station instead of
        with the body (the thesis's simplification of §5.6.2: the rodal's roll is dropped from
        the suspension terms).
    """

    name: str
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    roll: str = "body"


@dataclass(frozen=True)
class Body:
    """A rigid body with small motions in the track frame.

    Parameters
    ----------
    name : str
        Unique, e.g. ``"car 3"``, ``"bogie 2"``, ``"wheelset 4"``.
    kind : str
        ``"carbody"``, ``"bogie"``, ``"wheelset"``, ``"rodal"`` (single-axle running gear),
        ``"power car"``: names the body in mode labels.
    mass : float
        [kg].
    inertia : (float, float, float)
        Ix, Iy, Iz about the reference point [kg·m²].
    dofs : tuple of str
        Degrees of freedom it has (subset of :data:`BODY_DOFS`); the others are held at zero.
    markers : tuple of Marker
    station : int or None
        Running gear whose track-input channels this body reads (wheelsets and rodals), or
        whose track it is anchored to.
    x : float
        Position along the train from the rear [m] (plots; the delay of the track input).
    height : float
        Height of the reference point above the rail plane [m] (plots).
    spin_inertia, wheel_radius : float
        Iy of the rotating wheels [kg·m²] and their rolling radius [m]: their gyroscopic
        coupling of roll and yaw (wheelsets and rodals).
    local_names, categories : tuple of str, optional
        Names of the body's local coordinates and their motion categories (for mode labels);
        default ``("lateral", "vertical", "roll", "pitch", "yaw")`` and ``"<name> <motion>"``.
    floor_height : float, optional
        Carbodies: the floor's height in the reference of ``height`` [m] (where the default
        comfort sensors sit, :func:`raildyn.model.sensors.topology_sensors`).
    """

    name: str
    kind: str
    mass: float
    inertia: tuple[float, float, float]
    dofs: tuple[str, ...] = BODY_DOFS
    markers: tuple[Marker, ...] = ()
    station: int | None = None
    x: float = 0.0
    height: float = 0.0
    spin_inertia: float = 0.0
    wheel_radius: float = 0.0
    local_names: tuple[str, ...] = ()
    categories: tuple[str, ...] = ()
    floor_height: float | None = None

    def marker(self, name: str) -> Marker:
        for m in self.markers:
            if m.name == name:
                return m
        raise InputError(f"{self.name}.markers", f"no marker {name!r}; it has "
                         f"{', '.join(repr(m.name) for m in self.markers) or 'none'}")


@dataclass(frozen=True)
class Connection:
    """A force element between marker ``marker_a`` of ``body_a`` and ``marker_b`` of ``body_b``
    (``body_b = "track"``: anchored to the track under ``station``; ``"frame"``: to a fixed
    frame).

    ``kind`` names an element kind of :mod:`raildyn.model.kinds`; ``params`` are its validated
    parameters (SI units); ``path`` is where it was described (for error messages).
    """

    name: str
    kind: str
    body_a: str
    marker_a: str
    body_b: str
    marker_b: str = ""
    params: dict = field(default_factory=dict)
    station: int | None = None
    path: str = ""


@dataclass(frozen=True)
class Constraint:
    """A linear constraint ``Σ coef · b[body, dof] = input_row · r``.

    ``terms`` are ``((body, dof), coef)`` pairs; ``input_row`` (length n_inputs) or None;
    ``kind`` says what it stands for (``"joint"``, ``"guidance"``, ``"contact"``) — contact
    constraints are the ones a nonlinear model replaces by its contact geometry. ``joint``:
    ``(body_a, marker_a, body_b, marker_b)`` of an articulation (:func:`spherical_joint`).
    """

    name: str
    terms: tuple[tuple[tuple[str, str], float], ...]
    input_row: np.ndarray | None = None
    kind: str = "joint"
    joint: tuple[str, str, str, str] | None = None


@dataclass(frozen=True)
class Coordinate:
    """An independent coordinate: ``q = Σ coef · b[body, dof]``; ``unit`` "m" or "rad"."""

    name: str
    terms: tuple[tuple[tuple[str, str], float], ...]
    unit: str = "m"


@dataclass(frozen=True)
class Topology:
    """A whole train: bodies, connections, constraints, independent coordinates.

    ``n_stations`` running gears carry track-input channels (``n_inputs`` = 3 per station:
    alignment, level, cross level, as :data:`raildyn.model.track_inputs.INPUT_CHANNELS`).
    """

    bodies: tuple[Body, ...]
    connections: tuple[Connection, ...]
    constraints: tuple[Constraint, ...]
    coordinates: tuple[Coordinate, ...]
    n_stations: int

    @property
    def n_inputs(self) -> int:
        return 3 * self.n_stations

    @cached_property
    def _by_name(self) -> dict:
        return {b.name: b for b in self.bodies}

    def body(self, name: str, path: str = "body") -> Body:
        b = self._by_name.get(name)
        if b is not None:
            return b
        raise InputError(path, f"no body {name!r}; the bodies are "
                         f"{', '.join(repr(b.name) for b in self.bodies)}")

    def dof_index(self) -> dict[tuple[str, str], int]:
        """Index of every body degree of freedom in the vector b, body by body."""
        out, i = {}, 0
        for b in self.bodies:
            for d in BODY_DOFS:
                if d in b.dofs:
                    out[(b.name, d)] = i
                    i += 1
        return out

    def check(self) -> None:
        """Names unique and known, no element from a body to itself (errors name the field)."""
        names = [b.name for b in self.bodies]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise InputError("bodies", f"duplicate body names {sorted(dup)}")
        for b in self.bodies:
            bad = [d for d in b.dofs if d not in _DOF]
            if bad:
                raise InputError(f"{b.name}.dofs", f"unknown {bad}; allowed {BODY_DOFS}")
        for c in self.connections:
            path = c.path or c.name
            a = self.body(c.body_a, f"{path}.body_a")
            if c.marker_a:          # "" for elements of the body itself (wheel-rail contact)
                a.marker(c.marker_a)
            if c.body_b in (TRACK, FRAME):
                continue
            if c.body_b == c.body_a:
                raise InputError(path, f"connects body {c.body_a!r} to itself; an element "
                                 "acts between two different bodies (or a body and the track)")
            self.body(c.body_b, f"{path}.body_b").marker(c.marker_b)


@dataclass(frozen=True, eq=False)
class Reduction:
    """The constraints solved once: ``b = T q + T_r r`` (dense, read-only).

    ``index`` maps (body, dof) to the row of b; ``names``/``units`` are the independent
    coordinates'."""

    topology: Topology
    index: dict
    T: np.ndarray
    T_r: np.ndarray
    names: tuple[str, ...]
    units: tuple[str, ...]
    semi_gauge: float

    def rows(self, body: str, dofs=BODY_DOFS) -> tuple[np.ndarray, np.ndarray]:
        """(T rows, T_r rows) of the given degrees of freedom of a body (zeros where held)."""
        idx = np.array([self.index.get((body, d), -1) for d in dofs])
        held = idx < 0
        Tq, Tr = self.T[idx], self.T_r[idx]      # copies (fancy indexing)
        if held.any():
            Tq[held], Tr[held] = 0.0, 0.0
        return Tq, Tr

    def marker_rows(self, body: str, marker: str) -> tuple[np.ndarray, np.ndarray]:
        """Displacement (d_x, d_y, d_z) of a marker over q and over r: ``(3, n), (3, n_r)``.

        Held degrees of freedom contribute nothing; a marker with ``roll="track"`` takes the
        track's cant at its body's station for its roll (module docstring)."""
        b = self.topology.body(body)
        m = b.marker(marker)
        Tq, Tr = self.rows(body)
        y, z, phi, chi, psi = range(5)
        if m.roll == "track":
            Tq[phi] = 0.0
            Tr[phi] = cant_row(self.topology.n_inputs, b.station, self.semi_gauge)
        A = np.zeros((3, 5))
        A[0, chi], A[0, psi] = m.z, -m.y
        A[1, y], A[1, psi], A[1, phi] = 1.0, m.x, -m.z
        A[2, z], A[2, phi], A[2, chi] = 1.0, m.y, -m.x
        return A @ Tq, A @ Tr

    def rotation_rows(self, body: str, marker: str | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Rotations (φ, χ, ψ) of a body over q and r: ``(3, n), (3, n_r)`` (through a marker
        with ``roll="track"``, the roll is the track's cant)."""
        Tq, Tr = self.rows(body, ("roll", "pitch", "yaw"))
        if marker is not None:
            b = self.topology.body(body)
            if b.marker(marker).roll == "track":
                Tq[0] = 0.0
                Tr[0] = cant_row(self.topology.n_inputs, b.station, self.semi_gauge)
        return Tq, Tr


def point_terms(body: Body, marker: str, axis: str) -> tuple[tuple[tuple[str, str], float], ...]:
    """Displacement of a marker along ``axis`` ("y" or "z") as constraint or coordinate terms
    over its body's degrees of freedom (module docstring; held degrees of freedom dropped)."""
    m = body.marker(marker)
    coefs = ({"y": 1.0, "yaw": m.x, "roll": -m.z} if axis == "y"
             else {"z": 1.0, "roll": m.y, "pitch": -m.x})
    return tuple(((body.name, d), c) for d, c in coefs.items() if d in body.dofs and c != 0.0)


def spherical_joint(name: str, body_a: Body, marker_a: str, body_b: Body,
                    marker_b: str) -> tuple[Constraint, Constraint]:
    """An articulation: marker a of body a and marker b of body b stay together laterally and
    vertically (the longitudinal equation is not written: there is no longitudinal motion)."""
    out = []
    for axis in ("y", "z"):
        terms = point_terms(body_a, marker_a, axis) + tuple(
            (key, -v) for key, v in point_terms(body_b, marker_b, axis))
        out.append(Constraint(f"{name} {axis}", terms, kind="joint",
                              joint=(body_a.name, marker_a, body_b.name, marker_b)))
    return tuple(out)


def cant_row(n_inputs: int, station: int | None, semi_gauge: float) -> np.ndarray:
    """Track cant θc = c / (2 e0) [rad] of the cross level c under a station, as a row over r
    (e0 [m]: half the distance of the nominal contact points)."""
    if station is None:
        raise ModelError("a marker that rolls with the track needs its body's station")
    row = np.zeros(n_inputs)
    row[3 * station + 2] = 1.0 / (2.0 * semi_gauge)
    return row


_BLOCK = 64


def eliminate(topology: Topology, semi_gauge: float) -> Reduction:
    """Solve the constraints once: every body degree of freedom as ``T q + T_r r``.

    Parameters
    ----------
    topology : Topology
    semi_gauge : float
        e0 [m], half the distance of the nominal contact points (turns cross level into cant).

    Raises
    ------
    ModelError
        When the constraints and coordinates do not determine every degree of freedom (a
        body left free, or a coordinate that duplicates a constraint): the error names the
        body degrees of freedom that are undetermined.
    """
    topology.check()
    index = topology.dof_index()
    nb, nr = len(index), topology.n_inputs
    rows, cols, vals = [], [], []
    rhs_r = np.zeros((len(topology.constraints), nr))

    def add(r, terms, path):
        for (body, dof), coef in terms:
            key = (body, dof)
            if key not in index:
                topology.body(body, f"{path}.terms")
                raise InputError(f"{path}.terms", f"body {body!r} has no degree of freedom "
                                 f"{dof!r}; it has {topology.body(body).dofs}")
            rows.append(r)
            cols.append(index[key])
            vals.append(float(coef))

    for i, c in enumerate(topology.constraints):
        add(i, c.terms, f"constraint {c.name!r}")
        if c.input_row is not None:
            rhs_r[i] = c.input_row
    nc = len(topology.constraints)
    for i, q in enumerate(topology.coordinates):
        add(nc + i, q.terms, f"coordinate {q.name!r}")
    n = len(topology.coordinates)
    if nc + n != nb:
        raise ModelError(f"the topology has {nb} body degrees of freedom, {nc} constraints "
                         f"and {n} independent coordinates; they must add up "
                         f"({nc} + {n} ≠ {nb})")
    A = scipy.sparse.csc_matrix((vals, (rows, cols)), shape=(nb, nb))
    X = _solve_in_blocks(A, nc, n, rhs_r)
    if X is None:
        raise ModelError("the constraints and independent coordinates do not determine the "
                         "bodies' motion: " + _undetermined(topology, A.toarray(), index))
    T, T_r = X[:, :n], X[:, n:]
    T.setflags(write=False)
    T_r.setflags(write=False)
    units = tuple(q.unit for q in topology.coordinates)
    return Reduction(topology, index, T, T_r, tuple(q.name for q in topology.coordinates), units,
                     semi_gauge)


def _solve_in_blocks(A, nc: int, n: int, rhs_r: np.ndarray) -> np.ndarray | None:
    """``X = A⁻¹ [[0, C_r], [I, 0]]`` (constraint rows first), ``_BLOCK`` columns at a time
    on one BLAS thread, each block's right-hand side made on the fly and its residual checked;
    round-off below 1e-15 of the largest entry set to zero, so that every element keeps only
    the coordinates it really depends on. None when A is singular or the solution does not
    satisfy the equations (an undetermined motion).

    Blocks and one thread because SuperLU's many-column triangular solves are 20× slower
    threaded, and a whole right-hand side of a 400-car train is 80 MB (passes over it cost
    more than the solves)."""
    nb, nr = A.shape[0], rhs_r.shape[1]
    try:
        lu = scipy.sparse.linalg.splu(A)
    except RuntimeError:
        return None
    X = np.empty((nb, n + nr))
    big = 0.0
    with single_blas_thread():
        for k in range(0, n + nr, _BLOCK):
            stop = min(k + _BLOCK, n + nr)
            rhs = np.zeros((nb, stop - k))
            for c in range(k, min(stop, n)):            # coordinate columns: unit vectors
                rhs[nc + c, c - k] = 1.0
            if stop > n:                                # input columns: the constraints' rows
                lo = max(k, n)
                rhs[:nc, lo - k:] = rhs_r[:, lo - n:stop - n]
            x = lu.solve(rhs)
            if not np.all(np.isfinite(x)):
                return None
            scale = max(1.0, np.abs(x).max())
            if np.abs(A @ x - rhs).max() > 1e-9 * scale:
                return None
            X[:, k:stop] = x
            big = max(big, scale)
    X[np.abs(X) < 1e-15 * big] = 0.0
    return X


def _undetermined(topology: Topology, A: np.ndarray, index: dict) -> str:
    """The body degrees of freedom spanned by the null space of the constraint matrix."""
    _, s, vt = np.linalg.svd(A)
    null = vt[s < 1e-10 * s.max()] if s.size else vt
    names = {i: f"{b}.{d}" for (b, d), i in index.items()}
    hit = sorted({names[i] for v in null for i in np.flatnonzero(np.abs(v) > 1e-6)})
    return ", ".join(hit[:12]) + (" …" if len(hit) > 12 else "") or "(rank-deficient rows)"
