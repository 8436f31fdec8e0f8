"""Modal analysis of the linearised model at a speed (docs/design.md §7.2).

State x = [q, q̇]; ẋ = A x with A = [[0, I], [−M⁻¹K, −M⁻¹D(V)]]. Eigenvalues s = σ ± iω,
frequency f = |ω|/2π [Hz], damping ratio ζ = −σ/|s|. Each eigenvalue also gets its condition
number for the quadratic eigenvalue problem (λ²M + λD + K) x = 0 (Tisseur 2000, Linear Algebra
Appl. 309, Thm. 5): κ(λ) = (|λ|²‖M‖ + |λ|‖D‖ + ‖K‖) ‖x‖ ‖y‖ / (|λ| |yᴴ(2λM + D)x|) — the relative
change of λ per relative change of M, D, K. The guidance kinematics make the system non-normal;
a large κ marks an eigenvalue that small modelling changes can move far.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..errors import InputError
from ..model.assembly import Model, assemble, check_speed
from ..results.modal import OSCILLATORY_HZ, ModalResult
from ..threads import single_blas_thread
from .body_labels import body_energy_fractions, grouped_energy_fractions, topology_labels

__all__ = ["modes", "state_matrix", "as_model", "mass_inverse_products", "dense_eigen_cost",
           "check_dense_size", "DENSE_EIGEN_MAX_STATES", "SPARSE_MODES"]

# Categories sharing at least this fraction of the kinetic energy enter a compound label.
SECOND_LABEL_FRACTION = 0.3

# Largest state count solved by the dense eigen-analysis (LAPACK geev + the inverse of the
# eigenvector matrix: ~0.4 GB and ~7e11 floating-point operations at 3000 states, a few
# minutes on one core). Beyond it :func:`modes` returns the SPARSE_MODES eigenvalues nearest
# the origin by shift-invert Arnoldi (scipy.sparse.linalg.eigs) on the sparse matrices.
DENSE_EIGEN_MAX_STATES = 3000
SPARSE_MODES = 60
# the shift of the shift-invert iteration [1/s]: just off the origin (a rigid-body mode at
# s = 0 would make A − σB singular), so the eigenvalues nearest s = 0 — the low-frequency
# band of the set's least-damped modes — converge first
SPARSE_SHIFT = 1e-3


def check_dense_size(model, n_solves: int = 1, what: str = "speeds") -> None:
    """Refuse up front a sweep of ``n_solves`` dense eigen-analyses of a model beyond
    :data:`DENSE_EIGEN_MAX_STATES` states, with the estimate (a root locus needs every
    eigenvalue at every speed: the sparse method does not apply)."""
    n = model.n_states
    if n <= DENSE_EIGEN_MAX_STATES:
        return
    mem, flops = dense_eigen_cost(n)
    raise InputError(what, f"{n_solves} dense eigen-analyses of {n} states (about "
                     f"{mem / 1e9:.2g} GB and {flops * n_solves:.2g} floating-point operations)"
                     f": beyond the limit of {DENSE_EIGEN_MAX_STATES} states; use a shorter "
                     "train, or raildyn modes (sparse, least-damped modes) at single speeds")


def dense_eigen_cost(n_states: int) -> tuple[float, float]:
    """Estimated memory [bytes] and floating-point operations of the dense eigen-analysis of
    ``n_states`` states: the real state matrix, the complex eigenvectors and their inverse
    (8 + 2·16 bytes per entry) and ~25 n³ operations for geev plus 8 n³ for the inverse."""
    n = float(n_states)
    return 40.0 * n * n, 33.0 * n ** 3


def as_model(system) -> Model:
    """Accept a Model, or a Train/Rig description to assemble."""
    return system if isinstance(system, Model) else assemble(system)


def mass_inverse_products(model: Model) -> tuple[np.ndarray, ...]:
    """M⁻¹K, M⁻¹D0, M⁻¹D1, M⁻¹G, M⁻¹Sf via one Cholesky factorisation of M."""
    cho = scipy.linalg.cho_factor(model.M)
    return tuple(scipy.linalg.cho_solve(cho, a) if a.size else a
                 for a in (model.K, model.D0, model.D1, model.G, model.Sf))


def state_matrix(model: Model, speed: float, products=None) -> np.ndarray:
    """First-order state matrix A(V) of the linear model for x = [q, q̇, s].

    Shape (2n + ni, 2n + ni); s are the internal states of series elements.
    """
    v = check_speed(speed)
    mk, md0, md1, mg, msf = products if products is not None else mass_inverse_products(model)
    n, ni = model.ndof, model.n_internal
    a = np.zeros((2 * n + ni, 2 * n + ni))
    a[:n, n:2 * n] = np.eye(n)
    a[n:2 * n, :n] = -mk
    a[n:2 * n, n:2 * n] = -(md0 + md1 / v + v * mg)
    if ni:
        a[n:2 * n, 2 * n:] = msf
        a[2 * n:, :n] = model.Sq
        a[2 * n:, 2 * n:] = model.Ss
    return a


def _quadratic_condition(model: Model, lam: np.ndarray, right: np.ndarray,
                         left_state: np.ndarray, damping: np.ndarray) -> np.ndarray:
    """Tisseur's relative condition number of each eigenvalue of λ²M + λD + K."""
    n = model.ndof
    x = right[:n]
    y = scipy.linalg.solve(model.M, left_state[n:], assume_a="pos")
    nm, nd, nk = (_norm2(a) for a in (model.M, damping, model.K))
    # yᴴ (2λM + D) x for every mode at once: two matrix products instead of a loop
    derivative = 2.0 * lam * (model.M @ x) + damping @ x
    denom = np.abs(lam) * np.abs(np.einsum("ij,ij->j", y.conj(), derivative))
    num = ((np.abs(lam) ** 2 * nm + np.abs(lam) * nd + nk)
           * np.linalg.norm(x, axis=0) * np.linalg.norm(y, axis=0))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(denom > 0, num / np.where(denom > 0, denom, 1.0), np.inf)


def _norm2(a: np.ndarray) -> float:
    """Spectral norm ‖a‖₂ = √λ_max(aᵀa): the largest eigenvalue of the symmetric aᵀa alone
    (LAPACK syevr) costs half the singular values of a; the largest singular value comes
    out to round-off (4e-16 relative on the 13-car set's matrices)."""
    if not a.size:
        return 0.0
    n = a.shape[1]
    top = scipy.linalg.eigh(a.T @ a, eigvals_only=True, subset_by_index=[n - 1, n - 1],
                            check_finite=False)[0]
    return float(np.sqrt(max(top, 0.0)))


def kinetic_energy_fractions(model: Model, shapes: np.ndarray, motions=None
                             ) -> tuple[list[str], np.ndarray]:
    """Share of each motion category in the kinetic energy of each mode.

    Returns the category names and an array (n_categories, n_modes) whose columns sum to 1.
    ``motions``: ``model.body_rows[0] @ shapes`` when the caller has it already.
    """
    return grouped_energy_fractions(model, shapes, lambda e, li: e.categories[li], motions)


def label_modes(model: Model, eigenvalues: np.ndarray, shapes: np.ndarray,
                fractions=None, body_fractions=None, speed: float | None = None) -> list[str]:
    """A label per mode from its dominant motion (kinetic-energy share).

    A train built from a topology (``model.reduction`` set) names the body and its motion:
    ``"car 4 lateral"``, ``"bogie 2 yaw"``, ``"wheelset 2 hunting"``, ``"car lateral (cars
    3–9)"`` (:mod:`raildyn.linear.body_labels`; ``body_fractions`` from
    :func:`~raildyn.linear.body_labels.body_energy_fractions`; ``speed`` [m/s] sharpens its
    hunting test). The rig (one wheelset) and the lateral model keep: ``"car yaw"``, ``"car roll+car
    lateral"`` (second category ≥ 30 %), ``"bounce"`` / ``"pitch"`` for carbody vertical
    modes, ``"hunting"`` for an oscillatory mode of a solid wheelset that combines lateral and
    yaw; ``" (aperiodic)"`` marks a non-oscillatory mode.
    """
    if model.reduction is not None and not model.is_rig:
        keys, bfrac = body_fractions or body_energy_fractions(model, shapes)
        return topology_labels(model, eigenvalues, shapes, keys, bfrac, OSCILLATORY_HZ,
                               SECOND_LABEL_FRACTION, speed)
    cats, frac = fractions or kinetic_energy_fractions(model, shapes)
    solid = (model.description.wheels == "solid" if model.is_rig
             else model.description.running_gears[0].wheels == "solid")
    labels = []
    for i, s in enumerate(eigenvalues):
        order = np.argsort(frac[:, i])[::-1]
        first, second = cats[order[0]], cats[order[1]] if len(order) > 1 else None
        oscillatory = abs(s.imag) / (2 * np.pi) > OSCILLATORY_HZ
        lat = sum(frac[cats.index(c), i] for c in cats if c.endswith("lateral")
                  and not c.startswith("car"))
        yaw = sum(frac[cats.index(c), i] for c in cats if c.endswith("yaw")
                  and not c.startswith("car"))
        if solid and oscillatory and lat > 0.15 and yaw > 0.15:
            label = "hunting"
        else:
            label = {"car bounce": "bounce", "car pitch": "pitch"}.get(first, first)
            if second is not None and frac[order[1], i] >= SECOND_LABEL_FRACTION:
                label += "+" + {"car bounce": "bounce", "car pitch": "pitch"}.get(
                    second, second.replace("car ", "") if first.startswith("car")
                    and second.startswith("car") else second)
        if not oscillatory:
            label += " (aperiodic)"
        labels.append(label)
    # Only the least-damped lateral+yaw pair of a solid axle is its kinematic (hunting) mode.
    hunting = [i for i, lab in enumerate(labels) if lab == "hunting"]
    if hunting:
        zeta = -eigenvalues.real / np.abs(eigenvalues)
        least = min(zeta[i] for i in hunting)
        who = "wheelset" if model.is_rig else "rodal"
        for i in hunting:
            if zeta[i] > least + 1e-9:
                labels[i] = f"{who} lateral+yaw"
    return labels


def modes(system, speed: float, *, method: str = "auto",
          n_modes: int | None = None) -> ModalResult:
    """Eigenvalues, mode shapes and labels of the linear model at speed V.

    Parameters
    ----------
    system : Train, Rig or Model
    speed : float
        V [m/s], > 0.
    method : {"auto", "dense", "sparse"}
        ``"dense"``: every eigenvalue (LAPACK); ``"sparse"``: the ``n_modes`` eigenvalues
        nearest the origin by shift-invert Arnoldi; ``"auto"``: dense up to
        :data:`DENSE_EIGEN_MAX_STATES` states, sparse beyond.
    n_modes : int, optional
        Eigenvalues of the sparse method (default :data:`SPARSE_MODES`).

    Returns
    -------
    ModalResult
        Every eigenvalue of the state matrix (2·ndof + internal states), sorted by frequency
        then damping — or, sparse, the ``n_modes`` nearest the origin (condition numbers NaN:
        they need the left eigenvectors of the whole problem).
    """
    model = as_model(system)
    v = check_speed(speed)
    if method not in ("auto", "dense", "sparse"):
        raise InputError("method", f"got {method!r}; expected 'auto', 'dense' or 'sparse'")
    if method == "sparse" or (method == "auto" and model.n_states > DENSE_EIGEN_MAX_STATES):
        return _sparse_modes(model, v, SPARSE_MODES if n_modes is None else n_modes)
    with single_blas_thread():       # small dense problems: threads cost more than they give
        return _dense_modes(model, v)


def _dense_modes(model: Model, v: float) -> ModalResult:
    """Every eigenvalue, both eigenvector sets, condition numbers and labels (dense LAPACK)."""
    a = state_matrix(model, v)
    # one LAPACK call (dgeev) gives the left and the right eigenvectors
    lam, left, vec = scipy.linalg.eig(a, left=True, right=True, check_finite=False)
    order = np.lexsort((-lam.imag, lam.real, np.round(np.abs(lam.imag), 9)))
    lam, vec, left = lam[order], vec[:, order], left[:, order]
    # scale the left vectors so that yᴴ x = 1 (the normalisation of inv(X)ᴴ)
    overlap = np.einsum("ij,ij->j", left.conj(), vec)
    left = left / np.where(overlap != 0, overlap, 1.0).conj()
    if model.n_internal:
        # with internal states the problem is not quadratic: condition of the state matrix
        cond = np.linalg.norm(vec, axis=0) * np.linalg.norm(left, axis=0)
    else:
        cond = _quadratic_condition(model, lam, vec, left, model.damping(v))
    n = model.ndof
    shapes = _normalise(vec[:n])
    motions = model.body_rows[0] @ shapes      # every body's local motion, used three times
    cats, frac = kinetic_energy_fractions(model, shapes, motions)
    bodies = (body_energy_fractions(model, shapes, motions)
              if model.reduction is not None and not model.is_rig else None)
    labels = label_modes(model, lam, shapes, (cats, frac), bodies, v)
    if model.n_internal:
        # modes living in the dampers' strokes (massless series elements): a state share test
        internal = np.linalg.norm(vec[2 * n:], axis=0) / np.linalg.norm(vec, axis=0)
        labels = [("series elements (internal)" if share > 0.99 else lab)
                  for lab, share in zip(labels, internal)]
    return ModalResult.from_model(model, speed=v, eigenvalues=lam, shapes=shapes,
                                  labels=labels, condition=cond, energy_categories=cats,
                                  energy_fractions=frac, body_fractions=bodies,
                                  body_motions=motions)


def _sparse_modes(model: Model, v: float, k: int) -> ModalResult:
    """The ``k`` eigenvalues nearest the origin of A x = s B x (A = [[0, I, 0], [−K, −D(V),
    Sf], [Sq, 0, Ss]], B = diag(I, M, I), all sparse) by shift-invert Arnoldi
    (``scipy.sparse.linalg.eigs``, ARPACK) at :data:`SPARSE_SHIFT`."""
    import dataclasses

    import scipy.sparse as sp
    import scipy.sparse.linalg as sla
    from ..errors import AnalysisError

    n, ni = model.ndof, model.n_internal
    total = 2 * n + ni
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= total - 2:
        raise InputError("n_modes", f"got {k!r}; expected a whole number 1..{total - 2}")
    csr = sp.csr_matrix
    blocks = [[None, sp.identity(n), None], [-csr(model.K), -csr(model.damping(v)), None],
              [None, None, None]]
    if ni:
        blocks[1][2], blocks[2][0], blocks[2][2] = csr(model.Sf), csr(model.Sq), csr(model.Ss)
    else:
        blocks = [row[:2] for row in blocks[:2]]
    a = sp.bmat(blocks, format="csc")
    b = sp.block_diag([sp.identity(n), csr(model.M)] + ([sp.identity(ni)] if ni else []),
                      format="csc")
    try:
        lam, vec = sla.eigs(a, k=int(k), M=b, sigma=SPARSE_SHIFT, which="LM")
    except (sla.ArpackNoConvergence, sla.ArpackError, RuntimeError) as exc:
        raise AnalysisError(f"eigen solver failed: shift-invert Arnoldi for {k} modes of "
                            f"{total} states: {exc}") from None
    order = np.lexsort((-lam.imag, lam.real, np.round(np.abs(lam.imag), 9)))
    lam, vec = lam[order], vec[:, order]
    shapes = _normalise(vec[:n])
    cats, frac = kinetic_energy_fractions(model, shapes)
    bodies = (body_energy_fractions(model, shapes)
              if model.reduction is not None and not model.is_rig else None)
    labels = label_modes(model, lam, shapes, (cats, frac), bodies, v)
    res = ModalResult.from_model(model, speed=v, eigenvalues=lam, shapes=shapes, labels=labels,
                                 condition=np.full(lam.size, np.nan), energy_categories=cats,
                                 energy_fractions=frac, body_fractions=bodies)
    note = (f"sparse eigen-analysis: the {lam.size} eigenvalues nearest s = 0 of {total} states "
            f"(dense limit {DENSE_EIGEN_MAX_STATES} states); condition numbers not computed")
    return dataclasses.replace(res, notes=res.notes + (note,))


def _normalise(shapes: np.ndarray) -> np.ndarray:
    """Scale each shape so that its largest component is 1 (real)."""
    idx = np.argmax(np.abs(shapes), axis=0)
    pivot = shapes[idx, np.arange(shapes.shape[1])]
    pivot[pivot == 0] = 1.0
    return shapes / pivot
