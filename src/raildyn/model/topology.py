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
from functools import cached_property, lru_cache

import numpy as np
import scipy.linalg
import scipy.linalg.lapack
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
        seen: set[str] = set()
        dup: set[str] = set()
        for b in self.bodies:
            (dup if b.name in seen else seen).add(b.name)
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
    """The constraints solved once: ``b = T q + T_r r``.

    ``T`` (body degrees of freedom × coordinates) and ``T_r`` (× track inputs) are sparse CSR
    matrices, read-only (a body's motion depends on a few nearby coordinates: dense, they
    would grow with the square of the train's length); :meth:`row` and :meth:`rows` give
    dense rows. ``index`` maps (body, dof) to the row of b; ``names``/``units`` are the
    independent coordinates'."""

    topology: Topology
    index: dict
    T: scipy.sparse.csr_matrix
    T_r: scipy.sparse.csr_matrix
    names: tuple[str, ...]
    units: tuple[str, ...]
    semi_gauge: float

    def row(self, body: str, dof: str) -> np.ndarray:
        """Dense row of T of one degree of freedom of a body, ``(n,)`` (zeros if held)."""
        return _dense_rows(self.T, (self.index.get((body, dof), -1),))[0]

    def moves(self, body: str, dof: str) -> bool:
        """True when the degree of freedom exists and moves with some coordinate (a nonzero
        row of T; one the track prescribes has a zero row)."""
        i = self.index.get((body, dof))
        return i is not None and self.T.indptr[i + 1] > self.T.indptr[i]

    def rows(self, body: str, dofs=BODY_DOFS) -> tuple[np.ndarray, np.ndarray]:
        """Dense (T rows, T_r rows) of the given degrees of freedom of a body (zeros where
        held)."""
        cq, bq, cr, br = self._block(body)
        sel = _selection(tuple(dofs))
        Tq = np.zeros((len(dofs), self.T.shape[1]))
        Tq[:, cq] = bq[sel]
        Tr = np.zeros((len(dofs), self.T_r.shape[1]))
        if cr.size:
            Tr[:, cr] = br[sel]
        return Tq, Tr

    @cached_property
    def _compact(self) -> tuple:
        """Every body's five rows of T and T_r on their nonzero columns, made at once:
        ``(body number by name, (columns, rows, offsets) over q, the same over r)`` — body
        k's rows are ``rows[:, offsets[k]:offsets[k + 1]]`` (5 × its columns, zeros where
        held) on ``columns[offsets[k]:offsets[k + 1]]``."""
        bodies = self.topology.bodies
        owner = np.full(len(self.index), -1, dtype=np.int64)
        slot = np.zeros(len(self.index), dtype=np.int64)
        for (body, dof), i in self.index.items():
            slot[i] = _DOF[dof]
        number = {b.name: k for k, b in enumerate(bodies)}
        for (body, dof), i in self.index.items():
            owner[i] = number[body]
        return (number, _compact_by_body(self.T, owner, slot, len(bodies)),
                _compact_by_body(self.T_r, owner, slot, len(bodies)))

    def _block(self, body: str):
        """``(columns over q, (5, c) rows of T, columns over r, (5, c_r) rows of T_r)`` of a
        body's five degrees of freedom on their nonzero columns (zeros where held)."""
        number, (cq, bq, oq), (cr, br, orr) = self._compact
        k = number.get(body)
        if k is None:
            self.topology.body(body)
        return (cq[oq[k]:oq[k + 1]], bq[:, oq[k]:oq[k + 1]],
                cr[orr[k]:orr[k + 1]], br[:, orr[k]:orr[k + 1]])

    def marker_rows(self, body: str, marker: str) -> tuple[np.ndarray, np.ndarray]:
        """Displacement (d_x, d_y, d_z) of a marker over q and over r: ``(3, n), (3, n_r)``.

        Held degrees of freedom contribute nothing; a marker with ``roll="track"`` takes the
        track's cant at its body's station for its roll (module docstring)."""
        b = self.topology.body(body)
        m = b.marker(marker)
        A = _marker_matrix(m.x, m.y, m.z)
        phi = _DOF["roll"]
        if m.roll == "track":
            Tq, Tr = self.rows(body)
            Tq[phi] = 0.0
            Tr[phi] = cant_row(self.topology.n_inputs, b.station, self.semi_gauge)
            return A @ Tq, A @ Tr
        # on the body's nonzero columns only (the rest of A T is zero)
        cq, bq, cr, br = self._block(body)
        Jq = np.zeros((3, self.T.shape[1]))
        Jq[:, cq] = A @ bq
        Jr = np.zeros((3, self.T_r.shape[1]))
        Jr[:, cr] = A @ br
        return Jq, Jr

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


@lru_cache(maxsize=4096)
def _marker_matrix(x: float, y: float, z: float) -> np.ndarray:
    """(d_x, d_y, d_z) of a point at (x, y, z) from the reference point over the body's
    (y, z, φ, χ, ψ) (module docstring), read-only: remembered per position, the same
    markers are asked for by every element that uses them."""
    A = np.zeros((3, 5))
    iy, iz, phi, chi, psi = range(5)
    A[0, chi], A[0, psi] = z, -y
    A[1, iy], A[1, psi], A[1, phi] = 1.0, x, -z
    A[2, iz], A[2, phi], A[2, chi] = 1.0, y, -x
    A.setflags(write=False)
    return A


@lru_cache(maxsize=64)
def _selection(dofs: tuple[str, ...]):
    """Rows of :data:`BODY_DOFS` order picking ``dofs``: a slice when they are consecutive
    (a view, no copy), else a list."""
    sel = [_DOF[d] for d in dofs]
    if sel and sel == list(range(sel[0], sel[0] + len(sel))):
        return slice(sel[0], sel[0] + len(sel))
    return sel


def _dense_rows(m, idx) -> np.ndarray:
    """Rows ``idx`` of a CSR matrix as a new dense array (a row -1 is zeros)."""
    out = np.zeros((len(idx), m.shape[1]))
    ptr, ind, data = m.indptr, m.indices, m.data
    for k, i in enumerate(idx):
        if i >= 0:
            a, b = ptr[i], ptr[i + 1]
            out[k, ind[a:b]] = data[a:b]
    return out


def _compact_by_body(m, owner: np.ndarray, slot: np.ndarray, n_bodies: int):
    """A CSR matrix's rows grouped by body on each body's nonzero columns: ``(columns,
    (5, total) rows, offsets)`` (row i belongs to body ``owner[i]`` as its degree of freedom
    ``slot[i]`` of :data:`BODY_DOFS`)."""
    row = np.repeat(np.arange(m.shape[0]), np.diff(m.indptr))
    key = owner[row] * m.shape[1] + m.indices
    pairs, inv = np.unique(key, return_inverse=True)
    rows = np.zeros((len(BODY_DOFS), pairs.size))
    rows[slot[row], inv] = m.data
    offsets = np.searchsorted(pairs // max(m.shape[1], 1), np.arange(n_bodies + 1))
    return pairs % max(m.shape[1], 1), rows, offsets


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


#: Initial half-width of a block's window beyond the span of its right-hand side [degrees of
#: freedom, in the order along the train]; doubled for a block whose check fails.
_MARGIN = 24
#: Largest span of right-hand side rows one block of columns covers [degrees of freedom].
_SPAN = 96
#: Most columns solved together.
_COLUMNS = 96
#: Up to this many degrees of freedom the whole system is solved at once.
_SMALL = 400


def eliminate(topology: Topology, semi_gauge: float) -> Reduction:
    """Solve the constraints once: every body degree of freedom as ``T q + T_r r``.

    Parameters
    ----------
    topology : Topology
    semi_gauge : float
        e0 [m], half the distance of the nominal contact points (turns cross level into cant).

    Returns
    -------
    Reduction
        With T and T_r sparse (CSR): a body's motion depends on a few nearby coordinates and
        track channels, and the elimination is linear in the train's length (:func:`_solve`).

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
    inputs = []                       # (constraint, its input row)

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
            inputs.append((i, np.asarray(c.input_row, float)))
    nc = len(topology.constraints)
    for i, q in enumerate(topology.coordinates):
        add(nc + i, q.terms, f"coordinate {q.name!r}")
    n = len(topology.coordinates)
    if nc + n != nb:
        raise ModelError(f"the topology has {nb} body degrees of freedom, {nc} constraints "
                         f"and {n} independent coordinates; they must add up "
                         f"({nc} + {n} ≠ {nb})")
    A = scipy.sparse.csc_matrix((vals, (rows, cols)), shape=(nb, nb))
    X = _solve(A, nc, n, nr, inputs, topology)
    if X is None:
        raise ModelError("the constraints and independent coordinates do not determine the "
                         "bodies' motion: " + _undetermined(topology, A.toarray(), index))
    if isinstance(X, np.ndarray):
        T, T_r = _dense_to_csr(X[:, :n]), _dense_to_csr(X[:, n:])
    else:
        T, T_r = X[:, :n].tocsr(), X[:, n:].tocsr()
        T.sort_indices()
        T_r.sort_indices()
    for m in (T, T_r):
        for a in (m.data, m.indices, m.indptr):
            a.setflags(write=False)
    units = tuple(q.unit for q in topology.coordinates)
    return Reduction(topology, index, T, T_r, tuple(q.name for q in topology.coordinates), units,
                     semi_gauge)


def _dense_to_csr(x: np.ndarray) -> scipy.sparse.csr_matrix:
    """A dense matrix's nonzero entries as CSR (sorted indices), built from its nonzero
    pattern directly."""
    r, c = np.nonzero(x)
    indptr = np.zeros(x.shape[0] + 1, dtype=np.int32)
    np.cumsum(np.bincount(r, minlength=x.shape[0]), out=indptr[1:])
    return scipy.sparse.csr_matrix((x[r, c], c.astype(np.int32), indptr), shape=x.shape)


def _train_order(topology: Topology) -> np.ndarray:
    """The body degrees of freedom (rows of b) ordered along the train: body by body by
    position x (stable, so bodies at one station keep the topology's order)."""
    starts, i = [], 0
    for b in topology.bodies:
        starts.append((i, i + sum(d in b.dofs for d in BODY_DOFS)))
        i = starts[-1][1]
    by_x = sorted(range(len(topology.bodies)), key=lambda k: topology.bodies[k].x)
    return np.array([d for k in by_x for d in range(*starts[k])], dtype=np.int64)


def _solve(A, nc: int, n: int, nr: int, inputs, topology: Topology):
    """``X = A⁻¹ B`` with the right-hand sides ``B = [[0, C_r], [I, 0]]`` (coordinate j is
    row nc + j; ``inputs`` are the constraints' rows of C_r), linear in the train's length:
    dense for a few cars, else sparse; None when A is singular or a column's solution does
    not satisfy the equations (an undetermined motion).

    With the degrees of freedom ordered along the train and the equations by the first one
    they touch, A is banded, and the solution of a right-hand side that touches a few nearby
    equations (a coordinate's definition, a track channel's constraints) is zero beyond a few
    bodies: the columns are solved in blocks of nearby right-hand sides, each on a window
    ``U`` of the degrees of freedom around them, with the solution outside ``U`` taken zero.
    The window's system — every equation that touches ``U``, over the columns ``U`` — has
    full column rank when A is regular; its LU with row pivoting (which keeps a structural
    zero exactly zero) solves it, and the residual of the whole system is checked: the
    equations that do not touch ``U`` hold trivially (their right-hand side is zero by the
    block's construction), the others are the window's rows. A block whose check fails is
    solved again on a window twice as wide, and on the whole system (A's sparse LU) when the
    window would be most of it. Round-off below 1e-15 of the largest entry is set to zero, so
    that every element keeps only the coordinates it really depends on.

    A's sparse LU is made once all the same: it tells a singular A (a structurally free or
    redundant motion) whatever the windows saw."""
    nb, ncol = A.shape[0], n + nr
    try:
        lu = scipy.sparse.linalg.splu(A)
    except RuntimeError:
        return None
    if nb <= _SMALL:                  # a few cars: the whole system at once costs less
        rhs = np.zeros((nb, ncol))
        rhs[nc + np.arange(n), np.arange(n)] = 1.0
        for i, row in inputs:
            rhs[i, n:] = row
        with single_blas_thread():
            x = _checked_solve(A, lu, rhs)
        if x is not None:
            x[np.abs(x) < 1e-15 * np.abs(x).max(initial=0.0)] = 0.0
        return x
    ri, rc, rv = [], [], []
    for i, row in inputs:
        nz = np.flatnonzero(row)
        ri.append(np.full(nz.size, i))
        rc.append(n + nz)
        rv.append(row[nz])
    B = scipy.sparse.csc_matrix(
        (np.concatenate([np.ones(n)] + rv),
         (np.concatenate([nc + np.arange(n)] + ri), np.concatenate([np.arange(n)] + rc))),
        shape=(nb, ncol))
    order = _train_order(topology)
    pos = np.empty(nb, dtype=np.int64)
    pos[order] = np.arange(nb)
    Ar = A.tocsr()
    cpos = pos[Ar.indices]
    row_of = np.repeat(np.arange(nb), np.diff(Ar.indptr))
    rmin, rmax = _segment_min_max(cpos, Ar.indptr, nb)
    rorder = np.lexsort((rmax, rmin))             # equations by the first dof they touch
    rpos = np.empty(nb, dtype=np.int64)
    rpos[rorder] = np.arange(nb)
    Ap = scipy.sparse.csr_matrix((Ar.data, (rpos[row_of], cpos)), shape=(nb, nb))
    rmin_s, rmax_s = rmin[rorder], rmax[rorder]
    reach = np.maximum.accumulate(rmax_s)
    # the right-hand sides with rows in the equations' order, and the span of each: the
    # dofs its equations touch
    Bc = B.tocsc()
    Bc.sort_indices()
    brow = rpos[Bc.indices]
    lo = _segment_min_max(rmin_s[brow], Bc.indptr, ncol)[0]
    hi = _segment_min_max(rmax_s[brow], Bc.indptr, ncol)[1]
    live = np.flatnonzero(hi >= 0)                # a column with a zero right-hand side: x = 0
    live = live[np.argsort(lo[live], kind="stable")]
    # the live columns in block order: a block's right-hand side is a run of columns whose
    # entries are scattered into a dense window
    Bl = scipy.sparse.csc_matrix((Bc.data, brow, Bc.indptr), shape=B.shape)[:, live]
    Bl.sort_indices()
    blocks, k = [], 0
    while k < live.size:
        stop, top = k + 1, hi[live[k]]
        while (stop < live.size and stop - k < _COLUMNS
               and max(top, hi[live[stop]]) - lo[live[k]] < _SPAN):
            top = max(top, hi[live[stop]])
            stop += 1
        blocks.append((k, stop, int(lo[live[k]]), int(top)))
        k = stop
    out_r, out_c, out_v = [], [], []
    big = 0.0
    with single_blas_thread():
        for k0, k1, span_lo, span_hi in blocks:
            cols = live[k0:k1]
            a, b = Bl.indptr[k0], Bl.indptr[k1]
            b_rows, b_vals = Bl.indices[a:b], Bl.data[a:b]
            b_cols = np.repeat(np.arange(k1 - k0), np.diff(Bl.indptr[k0:k1 + 1]))
            margin = _MARGIN
            while True:
                u0, u1 = max(0, span_lo - margin), min(nb, span_hi + 1 + margin)
                if 2 * (u1 - u0) > nb:
                    x, rws = _global_block(A, lu, B, cols, order)
                    break
                r0 = int(np.searchsorted(reach, u0, "left"))
                r1 = int(np.searchsorted(rmin_s, u1, "left"))
                sub = Ap[r0:r1, u0:u1].toarray()
                rhs = np.zeros((r1 - r0, k1 - k0))
                rhs[b_rows - r0, b_cols] = b_vals     # every entry is in the window's rows
                x = _window_solve(sub, rhs)
                if x is not None:
                    rws = order[u0:u1]
                    break
                margin *= 2
            if x is None or not np.all(np.isfinite(x)):
                return None
            big = max(big, float(np.abs(x).max(initial=0.0)))
            rr, cc = np.nonzero(x)
            out_r.append(rws[rr])
            out_c.append(cols[cc])
            out_v.append(x[rr, cc])
    r = np.concatenate(out_r) if out_r else np.zeros(0, np.int64)
    c = np.concatenate(out_c) if out_c else np.zeros(0, np.int64)
    v = np.concatenate(out_v) if out_v else np.zeros(0)
    keep = (v != 0.0) & (np.abs(v) >= 1e-15 * big)
    return scipy.sparse.csc_matrix((v[keep], (r[keep], c[keep])), shape=(nb, ncol))


def _segment_min_max(values: np.ndarray, indptr: np.ndarray, n: int):
    """Minimum and maximum of ``values`` over each of the n segments of a compressed
    matrix's ``indptr`` (an empty segment gives the int64 maximum and -1)."""
    lo = np.full(n, np.iinfo(np.int64).max, dtype=np.int64)
    hi = np.full(n, -1, dtype=np.int64)
    full = np.flatnonzero(np.diff(indptr) > 0)
    if full.size:
        lo[full] = np.minimum.reduceat(values, indptr[full])
        hi[full] = np.maximum.reduceat(values, indptr[full])
    return lo, hi


def _window_solve(sub: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """The solution of ``sub x = rhs`` (tall, full column rank), or None when there is none
    to round-off (residual above 1e-12 of the products' scale) or ``sub`` is rank deficient:
    the LU with row pivoting picks a square system, the other rows check it."""
    m, u = sub.shape
    if m < u:
        return None
    # LAPACK getrf of the tall matrix: sub[perm] = L U, L (m, u) unit lower trapezoidal
    lu, piv, info = scipy.linalg.lapack.dgetrf(sub)
    d = np.abs(np.diag(lu[:u]))
    scale = np.abs(sub).max(initial=0.0)
    if info != 0 or (d.size and d.min() <= 1e-13 * scale):
        return None
    perm = list(range(m))
    for i, p in enumerate(piv.tolist()):          # the row interchanges, in order
        perm[i], perm[p] = perm[p], perm[i]
    sel = perm[:u]                                 # sub[sel] = L[:u] U
    y = scipy.linalg.solve_triangular(lu[:u], rhs[sel], lower=True, unit_diagonal=True,
                                      check_finite=False)
    x = scipy.linalg.solve_triangular(lu[:u], y, check_finite=False)
    if np.abs(sub @ x - rhs).max(initial=0.0) > 1e-12 * max(1.0, np.abs(x).max()) * max(
            1.0, scale):
        return None
    return x


def _global_block(A, lu, B, cols, order):
    """A block's columns solved on the whole system (A's sparse LU), residual checked:
    ``(x, rows)`` with the rows of b in ``order`` (x None when the check fails)."""
    x = _checked_solve(A, lu, B[:, cols].toarray())
    return (None, None) if x is None else (x[order], order)


def _checked_solve(A, lu, rhs: np.ndarray) -> np.ndarray | None:
    """``A⁻¹ rhs`` by A's sparse LU, or None when it is not finite or does not satisfy the
    equations (residual above 1e-9 of the solution's scale)."""
    x = lu.solve(rhs)
    if not np.all(np.isfinite(x)):
        return None
    scale = max(1.0, np.abs(x).max(initial=0.0))
    if np.abs(A @ x - rhs).max(initial=0.0) > 1e-9 * scale:
        return None
    return x


def _undetermined(topology: Topology, A: np.ndarray, index: dict) -> str:
    """The body degrees of freedom spanned by the null space of the constraint matrix."""
    _, s, vt = np.linalg.svd(A)
    null = vt[s < 1e-10 * s.max()] if s.size else vt
    names = {i: f"{b}.{d}" for (b, d), i in index.items()}
    hit = sorted({names[i] for v in null for i in np.flatnonzero(np.abs(v) > 1e-6)})
    return ", ".join(hit[:12]) + (" …" if len(hit) > 12 else "") or "(rank-deficient rows)"
