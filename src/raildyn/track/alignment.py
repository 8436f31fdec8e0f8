"""Track geometry along the centre line: curvature, cant, heading and plan coordinates.

The circuit is piecewise: on segment i, with u = s − s_i the distance from its start,

* curvature κ(s) = κ_i + κ'_i u (constant on straights and arcs, linear on clothoids);
* cross level c(s) = c_i + c'_i u, c = z_left − z_right [m] (linear cant ramp on clothoids);
* heading αz(s) = αz_i + κ_i u + κ'_i u²/2 (αz = ∫κ ds, exact);
* cant angle αx(s) = asin(c / (2 e0)) (thesis eq. 5.27, sin αx = a_p / a_o), a right-handed
  rotation about the running direction, so αx < 0 in a canted left-hand curve;
* plan coordinates (x, y) = ∫ (cos αz, sin αz) ds in closed form: a chord for straights and arcs,
  Fresnel integrals (``scipy.special.fresnel``) for clothoids — no step-by-step integration.

2 e0 is ``track.contact_distance``, the lateral distance between the contact points on the two
rails (default gauge + 0.065 m = 1.500 m for standard gauge).

The evaluators take a flat, array-only :class:`Alignment` so that the angle kernel
:func:`angles_by_distance` can be compiled by numba (:func:`jit_angles_by_distance`).
Outside [0, L] the polynomials of the first/last segment are continued (a straight continues as
a straight); callers check the range (:func:`raildyn.track.kinematics.frame_kinematics` does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba.extending import register_jitable
from scipy.special import fresnel

from .spec import Track

__all__ = ["Alignment", "build_alignment", "segment_index", "angles_by_distance",
           "angles_by_distance_into", "jit_angles_by_distance", "curvature", "cross_level",
           "heading", "cant_angle", "plan_position", "ANGLE_ROWS"]

ANGLE_ROWS = ("curvature", "curvature_slope", "heading", "cant_angle", "cant_angle_slope",
              "cant_angle_curvature")
"""Row meaning of :func:`angles_by_distance`: κ [1/m], dκ/ds [1/m²], αz [rad], αx [rad],
dαx/ds [rad/m], d²αx/ds² [rad/m²]."""


@dataclass(frozen=True)
class Alignment:
    """Piecewise description of a circuit as flat float64 arrays (n = number of segments).

    Attributes
    ----------
    s_start : ndarray, shape (n + 1,)
        Distance at the start of each segment; the last entry is the total length L [m].
    kappa0, dkappa : ndarray, shape (n,)
        Curvature at the segment start [1/m] and its slope dκ/ds [1/m²].
    cross0, dcross : ndarray, shape (n,)
        Cross level c = z_left − z_right at the segment start [m] and dc/ds [m/m].
    heading0 : ndarray, shape (n,)
        Heading αz at the segment start [rad] (αz = 0 at s = 0, measured from x0 towards y0).
    x0, y0 : ndarray, shape (n,)
        Plan coordinates of the segment start [m] (origin at s = 0).
    contact_distance : float
        2 e0 [m].
    kinds : tuple of str
        Segment kinds, for plotting and messages.
    """

    s_start: np.ndarray
    kappa0: np.ndarray
    dkappa: np.ndarray
    cross0: np.ndarray
    dcross: np.ndarray
    heading0: np.ndarray
    x0: np.ndarray
    y0: np.ndarray
    contact_distance: float
    kinds: tuple[str, ...]

    @property
    def length(self) -> float:
        """Total length L [m]."""
        return float(self.s_start[-1])

    def kernel_arrays(self) -> tuple:
        """Arguments (after ``s``) of :func:`angles_by_distance`, in order."""
        return (self.s_start, self.kappa0, self.dkappa, self.cross0, self.dcross,
                self.heading0, float(self.contact_distance))


def build_alignment(track: Track) -> Alignment:
    """Build the piecewise geometry of ``track`` (segment start headings and positions chained).

    Parameters
    ----------
    track : Track

    Returns
    -------
    Alignment
    """
    n = len(track.segments)
    s_start = np.zeros(n + 1)
    kappa0, dkappa, cross0, dcross = (np.zeros(n) for _ in range(4))
    heading0, x0, y0 = np.zeros(n), np.zeros(n), np.zeros(n)
    for i, seg in enumerate(track.segments):
        L = seg.length
        s_start[i + 1] = s_start[i] + L
        kappa0[i] = seg.curvature_start
        dkappa[i] = (seg.curvature_end - seg.curvature_start) / L
        cross0[i] = seg.cross_level_start
        dcross[i] = (seg.cross_level_end - seg.cross_level_start) / L
        if i + 1 < n:
            u = np.array([L])
            dx, dy = _segment_displacement(u, heading0[i:i + 1], kappa0[i:i + 1],
                                           dkappa[i:i + 1])
            heading0[i + 1] = heading0[i] + kappa0[i] * L + 0.5 * dkappa[i] * L * L
            x0[i + 1] = x0[i] + dx[0]
            y0[i + 1] = y0[i] + dy[0]
    return Alignment(s_start, kappa0, dkappa, cross0, dcross, heading0, x0, y0,
                     float(track.contact_distance), tuple(s.kind for s in track.segments))


def segment_index(s_start: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Index of the segment holding each distance ``s`` (clipped to the first/last segment).

    A joint belongs to the segment that starts there.
    """
    idx = np.searchsorted(s_start, s, side="right") - 1
    return np.minimum(np.maximum(idx, 0), s_start.shape[0] - 2)


def angles_by_distance(s, s_start, kappa0, dkappa, cross0, dcross, heading0, contact_distance):
    """Curvature, heading and cant angle with their distance derivatives at distances ``s``.

    Allocates the result and fills it with :func:`angles_by_distance_into`; both are plain
    Python that numba compiles (:func:`jit_angles_by_distance`, and the simulation kernel
    calls :func:`angles_by_distance_into` on its own buffer). From Python, prefer the compiled
    :func:`jit_angles_by_distance` for long arrays.

    Parameters
    ----------
    s : ndarray, shape (m,)
        Distances along the centre line [m].
    s_start, kappa0, dkappa, cross0, dcross, heading0 : ndarray
        :class:`Alignment` arrays (``Alignment.kernel_arrays()``).
    contact_distance : float
        2 e0 [m].

    Returns
    -------
    ndarray, shape (6, m)
        Rows :data:`ANGLE_ROWS`: κ [1/m], dκ/ds [1/m²], αz [rad], αx [rad], dαx/ds [rad/m],
        d²αx/ds² [rad/m²], with αz = αz_i + κ_i u + κ'_i u²/2,
        αx = asin(c/(2e0)), dαx/ds = c'/√((2e0)² − c²), d²αx/ds² = c'² c/((2e0)² − c²)^{3/2}
        (c'' = 0 within a segment; the steps of c' at the joints are not impulses here).
    """
    out = np.empty((6, s.shape[0]))
    angles_by_distance_into(s, s_start, kappa0, dkappa, cross0, dcross, heading0,
                            contact_distance, out)
    return out


@register_jitable
def angles_by_distance_into(s, s_start, kappa0, dkappa, cross0, dcross, heading0,
                            contact_distance, out):
    """:func:`angles_by_distance` written into ``out`` (shape (6, m)), without allocating:
    the nonlinear simulation evaluates it at every right-hand-side call."""
    last = s_start.shape[0] - 2
    cd2 = contact_distance * contact_distance
    for k in range(s.shape[0]):
        sk = s[k]
        i = np.searchsorted(s_start, sk, side="right") - 1
        if i < 0:
            i = 0
        elif i > last:
            i = last
        u = sk - s_start[i]
        k0 = kappa0[i]
        dk = dkappa[i]
        dc = dcross[i]
        c = cross0[i] + dc * u
        d2 = cd2 - c * c
        root = math.sqrt(d2)
        out[0, k] = k0 + dk * u
        out[1, k] = dk
        out[2, k] = heading0[i] + k0 * u + 0.5 * dk * u * u
        out[3, k] = math.asin(c / contact_distance)
        out[4, k] = dc / root
        out[5, k] = dc * dc * c / (d2 * root)


@lru_cache(maxsize=1)
def jit_angles_by_distance():
    """:func:`angles_by_distance` compiled with ``numba.njit(cache=True)`` (compiled once)."""
    import numba

    return numba.njit(cache=True)(angles_by_distance)


def _rows(al: Alignment, s) -> np.ndarray:
    s = np.atleast_1d(np.asarray(s, dtype=float))
    return jit_angles_by_distance()(s.ravel(), *al.kernel_arrays()).reshape((6,) + s.shape)


def curvature(al: Alignment, s) -> np.ndarray:
    """Signed curvature κ(s) [1/m] (κ > 0 turning left); same shape as ``s`` (at least 1-D)."""
    return _rows(al, s)[0]


def heading(al: Alignment, s) -> np.ndarray:
    """Heading αz(s) = ∫κ ds [rad] of the centre line, measured from x0 towards y0."""
    return _rows(al, s)[2]


def cross_level(al: Alignment, s) -> np.ndarray:
    """Signed cross level c(s) = z_left − z_right [m] (negative in a canted left-hand curve)."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    idx = segment_index(al.s_start, s)
    return al.cross0[idx] + al.dcross[idx] * (s - al.s_start[idx])


def cant_angle(al: Alignment, s) -> np.ndarray:
    """Cant angle αx(s) = asin(c / (2 e0)) [rad] (eq. 5.27), right-handed about the running
    direction."""
    return _rows(al, s)[3]


def plan_position(al: Alignment, s) -> tuple[np.ndarray, np.ndarray]:
    """Plan coordinates (x, y) [m] of the centre line at distances ``s``.

    Closed forms: a chord u·sinc(κu/2π) at mid-chord heading for straights and arcs, Fresnel
    integrals C, S (``scipy.special.fresnel``) for clothoids:
    with θ(u) = φ + (κ'/2)(u + κ/κ')², λ = √(π/|κ'|), w = (u + κ/κ')/λ,
    ∫ e^{iθ} du = λ e^{iφ} [C(w) + i sgn(κ') S(w)] between the limits.

    Returns
    -------
    x, y : ndarray
        Same shape as ``s`` (at least 1-D).
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    flat = s.ravel()
    idx = segment_index(al.s_start, flat)
    u = flat - al.s_start[idx]
    dx, dy = _segment_displacement(u, al.heading0[idx], al.kappa0[idx], al.dkappa[idx])
    return (al.x0[idx] + dx).reshape(s.shape), (al.y0[idx] + dy).reshape(s.shape)


def _segment_displacement(u, theta0, k0, dk):
    """Displacement from the segment start after distance u (vectorised over segments)."""
    u = np.asarray(u, dtype=float)
    dx = np.empty_like(u)
    dy = np.empty_like(u)
    lin = dk == 0.0
    if np.any(lin):
        ul, kl, tl = u[lin], k0[lin], theta0[lin]
        chord = ul * np.sinc(kl * ul / (2.0 * np.pi))
        mid = tl + 0.5 * kl * ul
        dx[lin] = chord * np.cos(mid)
        dy[lin] = chord * np.sin(mid)
    cl = ~lin
    if np.any(cl):
        uc, kc, tc, a = u[cl], k0[cl], theta0[cl], dk[cl]
        sgn = np.sign(a)
        lam = np.sqrt(np.pi / np.abs(a))
        shift = kc / a
        phi = tc - 0.5 * kc * shift
        s1, c1 = fresnel((uc + shift) / lam)
        s0, c0 = fresnel(shift / lam)
        re = lam * (c1 - c0)
        im = lam * sgn * (s1 - s0)
        dx[cl] = re * np.cos(phi) - im * np.sin(phi)
        dy[cl] = re * np.sin(phi) + im * np.cos(phi)
    return dx, dy
