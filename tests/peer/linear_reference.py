"""Hand-built linear model of the neutral description in numpy (test helper code).

A reference for the Exudyn harness that shares none of its code paths: the small-motion
kinematics of rigid bodies written out, the constraints eliminated by an orthonormal null
space, the symmetric generalised eigenproblem solved by scipy.

Each body has q = (u_x, u_y, u_z, theta_x, theta_y, theta_z): displacement of the centre of
mass [m] and small rotation about the global axes [rad]. A material point at r from the
centre of mass moves by u + theta x r = B(r) q with B(r) = [I, -[r]x] (first order in theta,
exact for the linearisation about the reference). Then

- translational spring between points a and b: K += E^T diag(k) E with E q = B_b q_b - B_a q_a;
- rotational spring: K += R^T diag(k_rot) R with R q = theta_b - theta_a;
- spherical joint: E q = 0 (3 rows of the constraint matrix G);
- held DOF i of a body: q_i = 0 (1 row of G);
- M = blockdiag(m I, diag(Ixx, Iyy, Izz)).

With N an orthonormal basis of ker G, (N^T K N) w = omega^2 (N^T M N) w and v = N w.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_limits

from tests.peer.exudyn_model import (DOF_NAMES, ZERO_MODE_HZ, Body, Joint, ModeShapes, Spring,
                                     _coerce)


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def linear_matrices(bodies: Iterable, springs: Iterable = (), joints: Iterable = ()):
    """Mass, stiffness, damping and constraint matrices of the neutral description.

    Returns
    -------
    tuple
        (M [kg, kg m^2], K [N/m, N/rad, N m/rad], C [same over s], G (constraint rows),
        dof_labels), with 6 coordinates per body in the order given.
    """
    bodies = [_coerce(b, Body) for b in bodies]
    index = {b.name: 6 * i for i, b in enumerate(bodies)}
    com = {b.name: np.asarray(b.position, float) for b in bodies}
    n = 6 * len(bodies)
    mass = np.zeros((n, n))
    for b in bodies:
        i = index[b.name]
        mass[i:i + 3, i:i + 3] = b.mass * np.eye(3)
        mass[i + 3:i + 6, i + 3:i + 6] = np.diag(np.asarray(b.inertia, float))

    def point_map(name, point) -> np.ndarray:
        """3 x n map from q to the displacement of the material point at ``point``."""
        out = np.zeros((3, n))
        if name is not None:
            i = index[name]
            out[:, i:i + 3] = np.eye(3)
            out[:, i + 3:i + 6] = -_skew(np.asarray(point, float) - com[name])
        return out

    def rotation_map(name) -> np.ndarray:
        out = np.zeros((3, n))
        if name is not None:
            out[:, index[name] + 3:index[name] + 6] = np.eye(3)
        return out

    stiff = np.zeros((n, n))
    damp = np.zeros((n, n))
    for s in (_coerce(s, Spring) for s in springs):
        e = point_map(s.body_b, s.point_b) - point_map(s.body_a, s.point_a)
        r = rotation_map(s.body_b) - rotation_map(s.body_a)
        stiff += e.T @ np.diag(s.stiffness) @ e + r.T @ np.diag(s.rotational_stiffness) @ r
        damp += e.T @ np.diag(s.damping) @ e + r.T @ np.diag(s.rotational_damping) @ r
    rows = []
    for j in (_coerce(j, Joint) for j in joints):
        rows.append(point_map(j.body_a, j.point) - point_map(j.body_b, j.point))
    for b in bodies:
        for dof in b.fixed_dofs:
            row = np.zeros((1, n))
            row[0, index[b.name] + DOF_NAMES.index(dof)] = 1.0
            rows.append(row)
    constraints = np.vstack(rows) if rows else np.zeros((0, n))
    labels = tuple((b.name, dof) for b in bodies for dof in DOF_NAMES)
    return mass, stiff, damp, constraints, labels


def reference_modes(bodies: Iterable, springs: Iterable = (), joints: Iterable = (),
                    zero_mode_hz: float = ZERO_MODE_HZ) -> tuple[np.ndarray, ModeShapes]:
    """Undamped natural frequencies [Hz] and mass-normalised modes, as ``exudyn_modes``."""
    mass, stiff, _, constraints, labels = linear_matrices(bodies, springs, joints)
    basis = (scipy.linalg.null_space(constraints) if constraints.size
             else np.eye(mass.shape[0]))
    with threadpool_limits(1):
        w2, vec = scipy.linalg.eigh(basis.T @ stiff @ basis, basis.T @ mass @ basis)
    zero_w2 = (2 * np.pi * zero_mode_hz) ** 2
    keep = w2 >= zero_w2
    return (np.sqrt(w2[keep]) / (2 * np.pi),
            ModeShapes(vectors=basis @ vec[:, keep], dof_labels=labels,
                       n_zero_modes=int((~keep).sum()),
                       zero_frequencies_hz=np.sqrt(np.abs(w2[~keep])) / (2 * np.pi),
                       mass_diagonal=np.diag(mass).copy()))


def reference_damped_eigenvalues(bodies: Iterable, springs: Iterable = (),
                                 joints: Iterable = (), zero_mode_hz: float = ZERO_MODE_HZ
                                 ) -> np.ndarray:
    """Complex eigenvalues [1/s] of N^T (M s^2 + C s + K) N, as ``exudyn_damped_eigenvalues``.

    State x = (w, w'): x' = [[0, I], [-M_r^-1 K_r, -M_r^-1 C_r]] x.
    """
    mass, stiff, damp, constraints, _ = linear_matrices(bodies, springs, joints)
    basis = (scipy.linalg.null_space(constraints) if constraints.size
             else np.eye(mass.shape[0]))
    m_r, k_r, c_r = (basis.T @ a @ basis for a in (mass, stiff, damp))
    n = m_r.shape[0]
    with threadpool_limits(1):
        state = np.block([[np.zeros((n, n)), np.eye(n)],
                          [-np.linalg.solve(m_r, k_r), -np.linalg.solve(m_r, c_r)]])
        lam = scipy.linalg.eigvals(state)
    lam = lam[np.abs(lam) >= 2 * np.pi * zero_mode_hz]
    lam = lam[(lam.imag > 0) | (np.abs(lam.imag) <= 1e-12 * np.abs(lam))]
    return lam[np.argsort(np.abs(lam))]
