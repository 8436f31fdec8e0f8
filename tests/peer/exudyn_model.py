"""Exudyn model of a neutral multibody description, for the peer check of raildyn's modes.

Test helper code (not package code): it builds, from plain data, an Exudyn model of rigid
bodies, linear spring-dampers and spherical joints, and returns its undamped natural
frequencies about the reference configuration. raildyn's own topology layer is converted to
this description by the peer-check tests; the harness itself knows nothing about raildyn.

Neutral description (SI units, one global frame: x forward, y left, z up, right-handed)
--------------------------------------------------------------------------------------
``Body(name, mass, inertia, position, fixed_dofs=())``
    ``mass`` [kg]; ``inertia`` = (Ixx, Iyy, Izz) [kg m^2], principal moments about the centre
    of mass along the global axes; ``position`` = (x, y, z) [m] of the centre of mass at rest;
    ``fixed_dofs`` a subset of ``DOF_NAMES`` = ("x", "y", "z", "roll", "pitch", "yaw") held at
    zero (roll, pitch, yaw: small rotations about the global x, y, z axes [rad]).
``Spring(name, body_a, point_a, body_b, point_b, stiffness, damping=(0, 0, 0),
rotational_stiffness=(0, 0, 0), rotational_damping=(0, 0, 0))``
    ``body_b`` None means ground. ``point_a``/``point_b`` = global (x, y, z) [m] of the two
    ends at rest (the spring is unstressed at rest whatever their distance);
    ``stiffness`` = (kx, ky, kz) [N/m] and ``damping`` = (cx, cy, cz) [N s/m] along the global
    axes, acting on the relative displacement of the two ends; ``rotational_stiffness`` =
    (k_roll, k_pitch, k_yaw) [N m/rad] and ``rotational_damping`` [N m s/rad] act on the
    relative rotation of the two bodies about the global axes.
``Joint(name, body_a, body_b, point, axes=("x", "y", "z"))``
    spherical joint: the material points of ``body_a`` and ``body_b`` (None = ground) at the
    global ``point`` (x, y, z) [m] stay together along ``axes``; relative rotations are free.

Each item may also be given as a mapping with the same keys.

Exudyn elements (exudyn >= 1.9; checked with 1.13)
--------------------------------------------------
- body: ``NodeRigidBodyRxyz`` (Tait-Bryan angles x-y-z; at the reference all angles are zero,
  so the rotation matrix is I + skew(theta) to first order and the mass matrix is exactly
  diag(m, m, m, Ixx, Iyy, Izz)) with ``ObjectRigidBody``;
- translational spring: ``ObjectConnectorCartesianSpringDamper`` between two
  ``MarkerBodyPosition`` (global-axis stiffness and damping, offset = rest length vector);
- rotational spring: ``ObjectConnectorRigidBodySpringDamper`` between two ``MarkerBodyRigid``
  with only the rotational diagonal of its 6x6 stiffness/damping set;
- spherical joint: ``ObjectJointSpherical`` between two ``MarkerBodyPosition``;
- held DOF: ``ObjectConnectorCoordinate`` between a ``NodePointGround`` coordinate and the
  body node's coordinate (an algebraic constraint, so the DOF is held exactly).

The eigen-analysis is Exudyn's ``ComputeODE2Eigenvalues``: mass matrix and ODE2 Jacobian at
the initial state, projected into the null space of the constraint Jacobian (SVD) when there
are constraints, then the symmetric generalised eigenproblem K v = omega^2 M v.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields

import numpy as np
from threadpoolctl import threadpool_limits

DOF_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")

#: default threshold below which a frequency counts as a rigid-body (zero) mode [Hz]
ZERO_MODE_HZ = 1e-3


@dataclass(frozen=True)
class Body:
    """Rigid body of the neutral description (see the module docstring for units)."""

    name: str
    mass: float
    inertia: tuple[float, float, float]
    position: tuple[float, float, float]
    fixed_dofs: frozenset[str] = field(default_factory=frozenset)


@dataclass(frozen=True)
class Spring:
    """Linear spring-damper between two bodies or a body and ground (``body_b`` None)."""

    name: str
    body_a: str
    point_a: tuple[float, float, float]
    body_b: str | None
    point_b: tuple[float, float, float]
    stiffness: tuple[float, float, float]
    damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotational_stiffness: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotational_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Joint:
    """Spherical joint at a global point between two bodies (``body_b`` None = ground);
    ``axes``: the global translation axes it constrains (all three by default; ("y", "z")
    for a model without longitudinal motion, whose joints write no longitudinal equation)."""

    name: str
    body_a: str
    body_b: str | None
    point: tuple[float, float, float]
    axes: tuple[str, ...] = ("x", "y", "z")


@dataclass(frozen=True)
class ModeShapes:
    """Mode vectors of the retained (non-zero) modes.

    Attributes
    ----------
    vectors : numpy.ndarray, shape (6 * n_bodies, n_modes)
        Column j is mode j (same order as the frequencies), mass-normalised
        (v^T M v = 1, M in kg and kg m^2); rows follow ``dof_labels``.
    dof_labels : tuple of (str, str)
        (body name, dof name) of each row: the bodies in the order given, each with
        ``DOF_NAMES`` (x, y, z in m; roll, pitch, yaw in rad).
    n_zero_modes : int
        Number of modes excluded as rigid-body (zero-frequency) modes.
    zero_frequencies_hz : numpy.ndarray
        Their frequencies [Hz] (numerical noise), for the record.
    mass_diagonal : numpy.ndarray, shape (6 * n_bodies,)
        Diagonal of the mass matrix by row (m, m, m, Ixx, Iyy, Izz of each body)
        [kg, kg m^2]; the mass matrix is diagonal in these coordinates.
    """

    vectors: np.ndarray
    dof_labels: tuple[tuple[str, str], ...]
    n_zero_modes: int
    zero_frequencies_hz: np.ndarray
    mass_diagonal: np.ndarray

    def row(self, body: str, dof: str) -> int:
        """Row of ``vectors`` holding DOF ``dof`` of body ``body``."""
        return self.dof_labels.index((body, dof))

    def energy_fractions(self, mode: int) -> np.ndarray:
        """Share of each row in the kinetic energy of ``mode``: M_ii v_i^2 / (v^T M v)."""
        e = self.mass_diagonal * self.vectors[:, mode] ** 2
        return e / e.sum()

    def dominant(self, mode: int) -> tuple[str, str]:
        """(body, dof) holding the largest share of the kinetic energy of ``mode``."""
        return self.dof_labels[int(np.argmax(self.energy_fractions(mode)))]


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between the columns of ``a`` and ``b``.

    MAC_ij = (a_i . b_j)^2 / ((a_i . a_i)(b_j . b_j)), 1 for parallel shapes, 0 for
    orthogonal ones (Allemang, "The modal assurance criterion", 2003).
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return (a.T @ b) ** 2 / np.outer((a * a).sum(0), (b * b).sum(0))


def pair_modes(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pair the columns of ``a`` with those of ``b`` (same rows) by the largest total MAC.

    A one-to-one assignment (scipy.optimize.linear_sum_assignment on -MAC), so that two
    nearly equal frequencies (front and rear bogie, say) are matched by shape, not by order.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        For each column i of ``a`` (as many as min of the two), the column of ``b`` it pairs
        with and that pair's MAC.
    """
    from scipy.optimize import linear_sum_assignment

    m = mac(a, b)
    rows, cols = linear_sum_assignment(-m)
    return cols[np.argsort(rows)], m[rows, cols][np.argsort(rows)]


def _vec3(value, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be 3 finite numbers, got {value!r}")
    return arr


def _coerce(item, cls):
    if isinstance(item, cls):
        return item
    if isinstance(item, Mapping):
        allowed = {f.name for f in fields(cls)}
        unknown = set(item) - allowed
        if unknown:
            raise ValueError(f"{cls.__name__} {item.get('name', '?')!r}: unknown keys "
                             f"{sorted(unknown)}; allowed: {sorted(allowed)}")
        return cls(**item)
    raise ValueError(f"expected a {cls.__name__} or a mapping, got {type(item).__name__}")


def _check_body(b: Body) -> None:
    if not b.mass > 0:
        raise ValueError(f"body {b.name!r}: mass must be > 0 kg, got {b.mass!r}")
    inertia = _vec3(b.inertia, f"body {b.name!r}: inertia")
    if np.any(inertia <= 0):
        raise ValueError(f"body {b.name!r}: inertia must be > 0 kg m^2, got {b.inertia!r}")
    _vec3(b.position, f"body {b.name!r}: position")
    bad = set(b.fixed_dofs) - set(DOF_NAMES)
    if bad:
        raise ValueError(f"body {b.name!r}: fixed_dofs {sorted(bad)} not in {DOF_NAMES}")


def build_exudyn_model(bodies: Iterable, springs: Iterable = (), joints: Iterable = (),
                       gravity: float = 0.0):
    """Build (and assemble) the Exudyn system of a neutral description.

    Parameters
    ----------
    bodies, springs, joints : iterables of Body, Spring, Joint (or mappings)
        The neutral description (module docstring).
    gravity : float
        Acceleration of gravity [m/s^2] acting along -z (0: none). With gravity the static
        equilibrium is solved first and becomes the initial state.

    Returns
    -------
    tuple
        (SystemContainer, MainSystem, node index of each body by name, body list).
    """
    import exudyn as exu
    import exudyn.itemInterface as ei

    bodies = [_coerce(b, Body) for b in bodies]
    springs = [_coerce(s, Spring) for s in springs]
    joints = [_coerce(j, Joint) for j in joints]
    for b in bodies:
        _check_body(b)
    names = [b.name for b in bodies]
    if len(set(names)) != len(names):
        raise ValueError(f"body names must be unique, got {names}")
    if gravity and joints:
        # Exudyn's ODE2 Jacobian leaves out d(C_q^T lambda)/dq, the geometric stiffness of a
        # loaded joint (a pendulum hung from a spherical joint gets no gravity stiffness).
        raise NotImplementedError("gravity with spherical joints: Exudyn's eigen-analysis "
                                  "omits the geometric stiffness of the joint reactions")

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(ei.ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
    ground_node = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    ground_coord = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))

    com: dict[str, np.ndarray] = {}
    node_of: dict[str, int] = {}
    obj_of: dict[str, int] = {}
    for b in bodies:
        pos = _vec3(b.position, f"body {b.name!r}: position")
        ixx, iyy, izz = _vec3(b.inertia, f"body {b.name!r}: inertia")
        node = mbs.AddNode(ei.NodeRigidBodyRxyz(
            name=f"node_{b.name}", referenceCoordinates=[*pos, 0.0, 0.0, 0.0]))
        obj = mbs.AddObject(ei.ObjectRigidBody(
            name=b.name, mass=float(b.mass), inertia=[ixx, iyy, izz, 0.0, 0.0, 0.0],
            centerOfMass=[0.0, 0.0, 0.0], nodeNumber=node))
        com[b.name], node_of[b.name], obj_of[b.name] = pos, node, obj
        for dof in b.fixed_dofs:
            coord = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node,
                                                          coordinate=DOF_NAMES.index(dof)))
            mbs.AddObject(ei.ObjectConnectorCoordinate(
                name=f"hold_{b.name}_{dof}", markerNumbers=[ground_coord, coord]))
        if gravity:
            mass_marker = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=obj))
            mbs.AddLoad(ei.LoadMassProportional(markerNumber=mass_marker,
                                                loadVector=[0.0, 0.0, -float(gravity)]))

    def body_ref(name, what):
        if name is not None and name not in obj_of:
            raise ValueError(f"{what}: body {name!r} not among the bodies {names}")
        return (ground, np.zeros(3)) if name is None else (obj_of[name], com[name])

    def position_marker(name, point, what):
        obj, origin = body_ref(name, what)
        return mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=obj,
                                                   localPosition=list(point - origin)))

    def rigid_marker(name, point, what):
        obj, origin = body_ref(name, what)
        return mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=obj,
                                                localPosition=list(point - origin)))

    for s in springs:
        what = f"spring {s.name!r}"
        if s.body_a is None:
            raise ValueError(f"{what}: body_a must be a body (body_b None means ground)")
        pa = _vec3(s.point_a, f"{what}: point_a")
        pb = _vec3(s.point_b, f"{what}: point_b")
        k = _vec3(s.stiffness, f"{what}: stiffness")
        c = _vec3(s.damping, f"{what}: damping")
        kr = _vec3(s.rotational_stiffness, f"{what}: rotational_stiffness")
        cr = _vec3(s.rotational_damping, f"{what}: rotational_damping")
        if np.any(np.r_[k, c, kr, cr] < 0):
            raise ValueError(f"{what}: stiffness and damping must be >= 0")
        if np.any(k) or np.any(c):
            ma = position_marker(s.body_a, pa, what)
            mb = position_marker(s.body_b, pb, what)
            # force on b = -k * (p_b - p_a - offset): unstressed at rest with offset = pb - pa
            mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
                name=s.name, markerNumbers=[ma, mb], stiffness=list(k), damping=list(c),
                offset=list(pb - pa)))
        if np.any(kr) or np.any(cr):
            ma = rigid_marker(s.body_a, pa, what)
            mb = rigid_marker(s.body_b, pa, what)
            stiff = np.zeros((6, 6))
            damp = np.zeros((6, 6))
            stiff[3:, 3:] = np.diag(kr)
            damp[3:, 3:] = np.diag(cr)
            mbs.AddObject(ei.ObjectConnectorRigidBodySpringDamper(
                name=f"{s.name}_rot", markerNumbers=[ma, mb], stiffness=stiff,
                damping=damp))

    for j in joints:
        what = f"joint {j.name!r}"
        if j.body_a is None:
            raise ValueError(f"{what}: body_a must be a body (body_b None means ground)")
        p = _vec3(j.point, f"{what}: point")
        if not set(j.axes) <= {"x", "y", "z"} or not j.axes:
            raise ValueError(f"{what}: axes must be a non-empty subset of x, y, z")
        mbs.AddObject(ei.ObjectJointSpherical(
            name=j.name, markerNumbers=[position_marker(j.body_a, p, what),
                                        position_marker(j.body_b, p, what)],
            constrainedAxes=[int(a in j.axes) for a in "xyz"]))

    mbs.Assemble()
    if gravity:
        settings = exu.SimulationSettings()
        settings.solution.file.write = False
        settings.staticSolver.verboseMode = 0
        if not mbs.SolveStatic(settings, updateInitialValues=True):
            raise RuntimeError("Exudyn static equilibrium under gravity did not converge")
    return sc, mbs, node_of, bodies


def exudyn_modes(bodies: Iterable, springs: Iterable = (), joints: Iterable = (),
                 gravity: float = 0.0, zero_mode_hz: float = ZERO_MODE_HZ
                 ) -> tuple[np.ndarray, ModeShapes]:
    """Undamped natural frequencies of a neutral description, computed by Exudyn.

    The linearisation is about the reference configuration (or, with ``gravity``, about the
    static equilibrium under gravity, with the geometric stiffness of the preloaded springs
    that Exudyn's ODE2 Jacobian holds; not with joints, whose reaction geometric stiffness
    it omits: NotImplementedError). Constraints (held DOFs, spherical joints)
    are eliminated by Exudyn's null-space projection of the constraint Jacobian, so the
    problem solved is (N^T K N) w = omega^2 (N^T M N) w, v = N w.

    Parameters
    ----------
    bodies, springs, joints : iterables
        Neutral description (see the module docstring for fields and units).
    gravity : float
        Gravity [m/s^2] along -z; 0 (default) as in raildyn's linear suspension modes.
        Nonzero only without joints.
    zero_mode_hz : float
        Frequencies below this [Hz] are rigid-body modes and are excluded.

    Returns
    -------
    frequencies_hz : numpy.ndarray
        Undamped natural frequencies f = omega / (2 pi) [Hz] of the non-zero modes, ascending.
    modes : ModeShapes
        Their mass-normalised vectors by (body, dof), and the count of excluded zero modes.

    Raises
    ------
    ValueError
        Bad description; or a negative omega^2 (the reference is not a stable equilibrium).
    """
    _, mbs, node_of, body_list = build_exudyn_model(bodies, springs, joints, gravity)
    n_ae = mbs.systemData.AEsize()
    with threadpool_limits(1):   # small dense matrices: threads only contend
        eigvals, eigvecs = mbs.ComputeODE2Eigenvalues(
            useAbsoluteValues=False, ignoreAlgebraicEquations=False, autoAssemble=False,
            singularValuesTolerance=1e-10 if n_ae else 1e-12)
    eigvals = np.asarray(eigvals, dtype=float)
    eigvecs = np.asarray(eigvecs, dtype=float)
    zero_w2 = (2 * np.pi * zero_mode_hz) ** 2
    if np.any(eigvals < -zero_w2):
        raise ValueError(f"negative omega^2 {eigvals[eigvals < -zero_w2]} rad^2/s^2: the "
                         "configuration is not a stable equilibrium")
    keep = eigvals >= zero_w2
    rows = []
    labels = []
    for b in body_list:
        start = mbs.GetNodeODE2Index(node_of[b.name])
        rows.extend(range(start, start + 6))
        labels.extend((b.name, dof) for dof in DOF_NAMES)
    freqs = np.sqrt(eigvals[keep]) / (2 * np.pi)
    order = np.argsort(freqs)
    vectors = eigvecs[np.asarray(rows)][:, keep][:, order]
    zero_f = np.sqrt(np.abs(eigvals[~keep])) / (2 * np.pi)
    return freqs[order], ModeShapes(vectors=vectors, dof_labels=tuple(labels),
                                    n_zero_modes=int((~keep).sum()),
                                    zero_frequencies_hz=zero_f,
                                    mass_diagonal=mass_diagonal(body_list))


def mass_diagonal(bodies: Sequence[Body]) -> np.ndarray:
    """(m, m, m, Ixx, Iyy, Izz) of each body in turn [kg, kg m^2]."""
    return np.concatenate([[b.mass] * 3 + list(b.inertia) for b in bodies]).astype(float)


def exudyn_damped_eigenvalues(bodies: Iterable, springs: Iterable = (),
                              joints: Iterable = (), zero_mode_hz: float = ZERO_MODE_HZ
                              ) -> np.ndarray:
    """Complex eigenvalues lambda [1/s] of the damped system, computed by Exudyn.

    Exudyn writes M q'' + D q' + K q = 0 (projected into the constraint null space) as a
    first-order system and solves it densely; the eigenvalues come in conjugate pairs
    lambda = -zeta omega +- i omega sqrt(1 - zeta^2).

    Returns
    -------
    numpy.ndarray of complex
        One eigenvalue per oscillatory or overdamped pair with Im >= 0, those with
        |lambda| below 2 pi ``zero_mode_hz`` excluded, sorted by |lambda|. Natural frequency
        |lambda| / (2 pi) [Hz], damping ratio -Re(lambda) / |lambda|.
    """
    _, mbs, _, _ = build_exudyn_model(bodies, springs, joints, 0.0)
    with threadpool_limits(1):
        eigvals, _ = mbs.ComputeODE2Eigenvalues(
            computeComplexEigenvalues=True, useAbsoluteValues=False,
            ignoreAlgebraicEquations=False, autoAssemble=False,
            singularValuesTolerance=1e-10 if mbs.systemData.AEsize() else 1e-12)
    lam = np.asarray(eigvals, dtype=complex)
    lam = lam[(np.abs(lam) >= 2 * np.pi * zero_mode_hz)]
    # keep one of each conjugate pair; an overdamped pair is two real roots: keep both
    lam = lam[(lam.imag > 0) | (np.abs(lam.imag) <= 1e-12 * np.abs(lam))]
    return lam[np.argsort(np.abs(lam))]
