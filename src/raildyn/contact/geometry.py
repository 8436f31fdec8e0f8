"""Rigid wheel-rail contact geometry of a wheelset on two rails (the position problem).

For each lateral displacement ``u`` of the wheelset (positive towards the LEFT rail; axes x
forward, y left, z up) the wheelset is lowered and rolled until both wheels touch their rails
with zero gap and no penetration (rigid contact). The result gives the constraint functions of
the thesis (§5.3.2), ``w = Γw(u)`` and ``θ = Γθ(u)``, and per wheel the contact point, contact
angle γ, rolling radius r, lateral distance e and the curvatures needed by Hertz.

**Yaw is neglected**, as the thesis does in §5.3.2: the problem is solved in the vertical
cross-section of the wheelset (the contact point shift due to the yaw angle ψ, a second-order
effect for ψ of a few mrad, is not modelled).

Definitions (all SI)
--------------------
* Wheelset frame: origin at the axle centre, y along the axle (left positive), z up. A wheel
  profile point (y_p, z_p) (profile convention of :mod:`raildyn.contact.profiles`) sits at
  ``y = ±(b + y_p)``, ``z = -r0 + z_p`` (+ left wheel, - right wheel), with ``b = fb/2 - y_fb``
  the lateral position of the taping line (fb flange-back distance, y_fb the profile coordinate
  of the flange back, -0.070 m for S1002 and the EN 15302 reference wheels).
* Track frame: z = 0 at the top of the rails, the rails placed so that their gauge faces,
  ``gauge_depth`` below the top of each rail, are ``gauge`` apart.
* ``w``: rise of the axle centre with respect to the centred position ``u = 0``; ``θ``: roll,
  positive raising the left wheel.
* ``roll=False`` (option of :func:`compute_contact_table`): the roll is held at zero and each
  wheel is lowered onto its own rail; Δr is then the one of the EN 15302 Annex E reference
  functions, ``w`` the mean rise of the two wheels and ``θ = 0``.
* Per wheel i (left, right): ``gamma`` contact angle (angle of the common tangent to the
  track plane, positive when the normal force on the wheel pushes it towards the track centre),
  ``rolling_radius`` r = r0 - z_p(contact), ``lateral_distance`` e = |y| of the contact point in
  the wheelset frame, ``wheel_contact_y`` / ``rail_contact_y`` contact point in profile
  coordinates, ``curvature_x`` = cos γ / r (wheel curvature in the rolling direction; the rail is
  straight), ``curvature_y`` = κ_wheel + κ_rail, sum of the lateral profile curvatures (each
  positive where its body is convex towards the other, so the Hertz constants are
  A = curvature_x/2, B = curvature_y/2; a concave wheel throat on a convex rail gives
  1/R_rail - 1/R_wheel). The profile curvatures are fitted over ``curvature_window`` of arc
  length either side of the contact point (:meth:`raildyn.contact.profiles.Profile.curvature`),
  not taken from the second derivative of the Akima splines (C1 only).
* Δr = r_left - r_right.

Contact-point jumps are flagged where the wheel contact point moves by more than
``jump_threshold`` between two neighbouring table points; two-point contact where a second
local minimum of the wheel-rail gap, at least 2 mm from the first, is within
``two_point_tolerance`` of zero. On a table grid a true jump is a two-point contact at one
displacement u* between two grid points, which the grid usually misses; each jump interval is
therefore refined, by bisection in u (equal gaps at the old and the new contact region) and
by a scan of 32 sub-grid displacements with the same two-point criterion, and the two-point
contacts found are reported with the flagged table points as ranges of u
(:meth:`ContactTable.two_point_contact`; S1002/UIC60 1:40 at 1435 mm: the flange jump at
|u| = 6.245-6.252 mm, on grids of 0.05-0.2 mm). Flange contact where a contact point (first or
second) has a contact angle above ``flange_angle``.

States beyond flange climb are refused (:class:`~raildyn.errors.InputError` naming ``u_max``):
a contact angle above ``max_contact_angle`` or a contact point within ``flange_tip_margin`` of
the flange tip (the flange crest on the rail head, Δr saturated at the flange height).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import AnalysisError, InputError
from .profiles import CURVATURE_WINDOW, Profile, incline_rail, parse_inclination, resolve_profile

__all__ = ["ContactTable", "compute_contact_table", "profile_frame_gauge",
           "evaluate_ppoly_uniform", "evaluate_ppoly_uniform_into", "smooth_contact_jumps",
           "SMOOTHED"]

#: Table variables smoothed by the Akima splines (continuous in u apart from contact jumps).
SMOOTHED = ("w", "theta", "delta_r",
            "contact_angle_left", "contact_angle_right",
            "rolling_radius_left", "rolling_radius_right",
            "lateral_distance_left", "lateral_distance_right",
            "wheel_contact_y_left", "wheel_contact_y_right",
            "rail_contact_y_left", "rail_contact_y_right",
            "curvature_x_left", "curvature_x_right",
            "curvature_y_left", "curvature_y_right")

_UNITS = {"w": "m", "theta": "rad", "delta_r": "m", "contact_angle": "rad", "rolling_radius": "m",
          "lateral_distance": "m", "wheel_contact_y": "m", "rail_contact_y": "m",
          "curvature_x": "1/m", "curvature_y": "1/m", "secondary_gap": "m",
          "secondary_contact_angle": "rad", "secondary_wheel_contact_y": "m",
          "flange_contact": "1", "two_point_contact": "1"}

_LONG = {"w": "wheelset vertical displacement (rise of axle centre from u = 0)",
         "theta": "wheelset roll angle (positive raises the left wheel)",
         "delta_r": "rolling radius difference r_left - r_right",
         "contact_angle": "contact angle", "rolling_radius": "rolling radius",
         "lateral_distance": "lateral distance of contact point to wheelset centre",
         "wheel_contact_y": "contact point on the wheel profile (profile y)",
         "rail_contact_y": "contact point on the rail profile (profile y)",
         "curvature_x": "wheel curvature in rolling direction at contact",
         "curvature_y": "relative lateral curvature (wheel + rail, convex positive)",
         "secondary_gap": "gap at the second contact candidate (>= 2 mm from the first)",
         "secondary_contact_angle": "contact angle at the second contact candidate",
         "secondary_wheel_contact_y": "second contact candidate on the wheel profile",
         "flange_contact": "flange contact flag", "two_point_contact": "two-point contact flag"}


def _describe(name):
    base = name.rsplit("_", 1)[0] if name.endswith(("_left", "_right")) else name
    side = name.rsplit("_", 1)[1] if base != name else ""
    return _UNITS.get(base, "1"), (_LONG.get(base, name) + (f", {side} wheel" if side else ""))


# -- numba-friendly evaluation of the smoothed table --------------------------------------------
def evaluate_ppoly_uniform(x0, dx, coeffs, u):
    """Evaluate piecewise cubics on a uniform grid: values and first derivatives.

    Pure-numpy/numba-compatible (call it inside an ``@njit`` kernel after
    ``numba.njit(evaluate_ppoly_uniform)``; it uses only scalar arithmetic and array indexing).

    Parameters
    ----------
    x0, dx : float
        First breakpoint [m] and breakpoint spacing [m].
    coeffs : ndarray, shape (4, n_intervals, n_vars)
        Local power-basis coefficients (highest power first), as ``PPoly.c``.
    u : float
        Evaluation point [m]; clamped to the table range.

    Returns
    -------
    values, derivatives : ndarray, shape (n_vars,)
    """
    n = coeffs.shape[1]
    s = (u - x0) / dx
    k = int(np.floor(s))
    if k < 0:
        k = 0
    elif k > n - 1:
        k = n - 1
    t = u - (x0 + k * dx)
    if t < 0.0:
        t = 0.0
    elif t > dx:
        t = dx
    nv = coeffs.shape[2]
    val = np.empty(nv)
    der = np.empty(nv)
    for j in range(nv):
        c0 = coeffs[0, k, j]
        c1 = coeffs[1, k, j]
        c2 = coeffs[2, k, j]
        c3 = coeffs[3, k, j]
        val[j] = ((c0 * t + c1) * t + c2) * t + c3
        der[j] = (3.0 * c0 * t + 2.0 * c1) * t + c2
    return val, der


def evaluate_ppoly_uniform_into(val, der, x0, dx, coeffs, u):
    """:func:`evaluate_ppoly_uniform` writing into preallocated arrays (no allocation).

    Parameters
    ----------
    val, der : ndarray, shape (n_vars,)
        Output arrays for the values and the first derivatives [unit of each column, per m].
    x0, dx, coeffs, u
        As :func:`evaluate_ppoly_uniform`.

    Notes
    -----
    Same arithmetic as :func:`evaluate_ppoly_uniform`; compile with ``numba.njit`` for use in
    a kernel that calls it at every right-hand-side evaluation.
    """
    n = coeffs.shape[1]
    s = (u - x0) / dx
    k = int(np.floor(s))
    if k < 0:
        k = 0
    elif k > n - 1:
        k = n - 1
    t = u - (x0 + k * dx)
    if t < 0.0:
        t = 0.0
    elif t > dx:
        t = dx
    for j in range(coeffs.shape[2]):
        c0 = coeffs[0, k, j]
        c1 = coeffs[1, k, j]
        c2 = coeffs[2, k, j]
        c3 = coeffs[3, k, j]
        val[j] = ((c0 * t + c1) * t + c2) * t + c3
        der[j] = (3.0 * c0 * t + 2.0 * c1) * t + c2


@dataclass(frozen=True)
class ContactTable:
    """Contact geometry tables over the wheelset lateral displacement ``u`` [m].

    Attributes
    ----------
    u : ndarray
        Lateral displacement of the wheelset [m], uniform grid, positive towards the left rail.
    data : dict of str -> ndarray
        Table columns (see :data:`SMOOTHED` and the module docstring for names and units); also
        ``secondary_gap_*``, ``secondary_contact_angle_*``, ``secondary_wheel_contact_y_*``,
        ``flange_contact_*`` and ``two_point_contact_*``.
    attrs : dict
        Set-up (gauge, radii, flange-back distance, inclination, profile names, thresholds).
    profiles : dict of str -> (y, z) arrays, optional
        The wheel and rail profiles used (profile coordinates), for plots.
    """

    u: np.ndarray
    data: dict
    attrs: dict = field(default_factory=dict)
    profiles: dict = field(default_factory=dict)
    _splines: dict = field(default_factory=dict, repr=False, compare=False)

    # -- smoothing and fast evaluation -------------------------------------------------------
    @property
    def spline(self):
        """Akima interpolant of all :data:`SMOOTHED` columns (``scipy.interpolate.PPoly``)."""
        if "all" not in self._splines:
            from scipy.interpolate import Akima1DInterpolator
            y = np.column_stack([self.data[k] for k in SMOOTHED])
            self._splines["all"] = Akima1DInterpolator(self.u, y, axis=0)
        return self._splines["all"]

    def __call__(self, u, name: str, derivative: int = 0):
        """Smoothed column ``name`` (or its ``derivative``-th derivative) at ``u`` [m]."""
        if name not in SMOOTHED:
            raise InputError("name", f"{name!r} is not a smoothed table column; use one of "
                             f"{', '.join(SMOOTHED)}")
        self._check_range(u)
        j = SMOOTHED.index(name)
        return self.spline(np.asarray(u, float), nu=derivative)[..., j]

    def constraint(self, u):
        """Γw(u), Γθ(u) and their first derivatives dΓw/du [-], dΓθ/du [rad/m]."""
        self._check_range(u)
        v = self.spline(np.asarray(u, float))
        d = self.spline(np.asarray(u, float), nu=1)
        return v[..., 0], v[..., 1], d[..., 0], d[..., 1]

    def _check_range(self, u):
        u = np.asarray(u, float)
        if np.any(u < self.u[0] - 1e-12) or np.any(u > self.u[-1] + 1e-12):
            raise InputError("u", f"lateral displacement outside the table range "
                             f"[{self.u[0]:.4g}, {self.u[-1]:.4g}] m")

    def kernel_arrays(self):
        """Arrays for :func:`evaluate_ppoly_uniform` inside a numba kernel.

        Returns
        -------
        x0 : float, dx : float, coeffs : ndarray (4, n_intervals, n_vars), names : tuple
            ``names`` gives the column of each variable (:data:`SMOOTHED`).
        """
        sp = self.spline
        return float(sp.x[0]), float(sp.x[1] - sp.x[0]), np.ascontiguousarray(sp.c), SMOOTHED

    # -- summaries ------------------------------------------------------------------------------
    @property
    def delta_r(self):
        return self.data["delta_r"]

    def flange_contact_onset(self) -> dict:
        """Smallest displacement [m] with flange contact: ``left`` (u > 0) and ``right`` (u < 0,
        given as a negative number); NaN if none within the table."""
        out = {}
        for side, sign in (("left", 1.0), ("right", -1.0)):
            flag = self.data[f"flange_contact_{side}"].astype(bool) & (sign * self.u >= 0)
            k = np.flatnonzero(flag)
            out[side] = float(self.u[k[np.argmin(np.abs(self.u[k]))]]) if k.size else float("nan")
        return out

    def jumps(self) -> dict:
        """Displacements [m] (midpoints) where the contact point on each wheel jumps.

        For a table built with ``jump_smoothing > 0`` these are the jumps of the rigid
        (unsmoothed) solution, recorded before the smoothing (attributes ``contact_jumps_*``).
        """
        thr = self.attrs["jump_threshold"]
        out = {}
        if float(self.attrs.get("jump_smoothing", 0.0)) > 0.0:
            for side in ("left", "right"):
                text = str(self.attrs.get(f"contact_jumps_{side}", ""))
                out[side] = [float(v) for v in text.split(",") if v.strip()]
            return out
        for side in ("left", "right"):
            yw = self.data[f"wheel_contact_y_{side}"]
            k = np.flatnonzero(np.abs(np.diff(yw)) > thr)
            out[side] = [float(0.5 * (self.u[i] + self.u[i + 1])) for i in k]
        return out

    def two_point_contact(self) -> dict:
        """Ranges ``(u_start, u_end)`` [m] of two-point contact per wheel (``left``, ``right``).

        Contiguous table points flagged ``two_point_contact_*`` make a range; each contact
        jump refined to a two-point contact at u* (module docstring) extends the range it
        touches (within one grid step) or is a range of its own ``(u*, u*)``.
        """
        du = float(self.u[1] - self.u[0])
        out = {}
        for side in ("left", "right"):
            flag = np.asarray(self.data[f"two_point_contact_{side}"], bool)
            ranges = []
            for i in np.flatnonzero(flag):
                if ranges and i == ranges[-1][2] + 1:
                    ranges[-1][1], ranges[-1][2] = float(self.u[i]), i
                else:
                    ranges.append([float(self.u[i]), float(self.u[i]), i])
            ranges = [[lo, hi] for lo, hi, _ in ranges]
            text = str(self.attrs.get(f"two_point_jumps_{side}", ""))
            for us in (float(v) for v in text.split(",") if v.strip()):
                for r in ranges:
                    if r[0] - 1.01 * du <= us <= r[1] + 1.01 * du:
                        r[0], r[1] = min(r[0], us), max(r[1], us)
                        break
                else:
                    ranges.append([us, us])
            out[side] = [tuple(r) for r in sorted(ranges)]
        return out

    def delta_r_at(self, amplitudes):
        """Δr [m] at the given displacements [m] (Akima-smoothed)."""
        return self(np.asarray(amplitudes, float), "delta_r")

    # -- I/O -----------------------------------------------------------------------------------
    def to_dataset(self):
        """The table as an ``xarray.Dataset`` (dimension ``u``; profiles on their own dims)."""
        import xarray as xr
        ds = xr.Dataset(coords={"u": ("u", self.u, {"units": "m", "long_name":
                                                    "wheelset lateral displacement, + to left"})})
        for k, v in self.data.items():
            units, long = _describe(k)
            arr = np.asarray(v)
            if arr.dtype == bool:
                arr = arr.astype("i1")
            ds[k] = ("u", arr, {"units": units, "long_name": long})
        for k, (py, pz) in self.profiles.items():
            ds[f"profile_{k}_y"] = (f"profile_{k}", py, {"units": "m"})
            ds[f"profile_{k}_z"] = (f"profile_{k}", pz, {"units": "m"})
        ds.attrs.update({k: v for k, v in self.attrs.items()
                         if isinstance(v, (int, float, str))})
        ds.attrs["conventions"] = ("x forward, y left, z up; u positive towards the left rail; "
                                   "yaw neglected (thesis 5.3.2)")
        return ds

    def to_netcdf(self, path):
        """Write the table to a NetCDF file."""
        self.to_dataset().to_netcdf(path)

    @classmethod
    def from_netcdf(cls, path) -> "ContactTable":
        """Read a table written by :meth:`to_netcdf`."""
        import xarray as xr
        with xr.open_dataset(path) as ds:
            ds = ds.load()
        data, profiles = {}, {}
        for k in ds.data_vars:
            if k.startswith("profile_"):
                continue
            arr = ds[k].values
            if k.startswith(("flange_contact", "two_point_contact")):
                arr = arr.astype(bool)
            data[k] = arr
        for k in ds.data_vars:
            if k.startswith("profile_") and k.endswith("_y"):
                name = k[len("profile_"):-2]
                profiles[name] = (ds[k].values, ds[f"profile_{name}_z"].values)
        attrs = {k: v.item() if hasattr(v, "item") else v for k, v in ds.attrs.items()
                 if k != "conventions"}
        return cls(ds["u"].values, data, attrs, profiles)

    def plot(self, kind: str = "delta_r", ax=None, **kwargs):
        """Plot via :mod:`raildyn.plotting.contact` (``kind``: 'delta_r', 'contact_angle',
        'rolling_radius', 'contact_points'). Returns the matplotlib Figure."""
        from ..plotting.contact import plot_contact_table
        return plot_contact_table(self, kind=kind, ax=ax, **kwargs)


# -- the position problem -----------------------------------------------------------------------
@dataclass(frozen=True)
class _Side:
    Y: np.ndarray       # wheel points in wheelset frame (lateral), shape (M,)
    Z: np.ndarray       # wheel points in wheelset frame (vertical)
    yp: np.ndarray      # the same points in wheel-profile coordinates
    rail_y: np.ndarray  # rail in track frame, increasing y
    rail_z: np.ndarray
    sign: float         # +1 left, -1 right
    rail_offset: float  # track y of rail profile origin = sign * (rail_offset + y_profile)
    rail_dzdy: np.ndarray  # dz/dy of the rail in the track frame at rail_y (computed once)


def _rail_placement(rail: Profile, gauge_half: float, depth: float):
    """Lateral offset so that the gauge face at ``depth`` below the top is at ``gauge_half``."""
    z = rail.z - rail.z.max()
    level = -depth
    k_top = int(np.argmax(z))
    below = np.flatnonzero(z[:k_top] < level)
    if below.size == 0:
        raise InputError("gauge_depth", f"{depth} m: the rail profile {rail.name!r} does not "
                         f"reach {depth * 1e3:.1f} mm below its top on the gauge side")
    k = below[-1]
    yg = np.interp(level, [z[k], z[k + 1]], [rail.y[k], rail.y[k + 1]])
    return gauge_half - yg


def profile_frame_gauge(rail, *, flange_back: float = 1.360, flange_back_y: float = -0.070,
                        gauge_depth: float = 0.014) -> float:
    """Track gauge [m] that puts the rail profile origin under the taping line of the wheel.

    When wheel and rail profiles are given in one common frame (wheel taping line at y = 0 and
    the rail drawn where it lies under the centred wheel, as the EN 15302 / UIC 519 reference
    profiles are), the set-up is fixed by that frame: the rail's y = 0 is at the lateral
    position of the taping line, ``b = flange_back / 2 - flange_back_y`` from the track
    centre. The gauge that :func:`compute_contact_table` needs for it is

        gauge = 2 (b + y_g),

    with ``y_g`` the profile coordinate of the gauge face ``gauge_depth`` below the top of the
    rail (negative, gauge side).

    Parameters
    ----------
    rail : Profile or str
        Rail profile as it will be used (already inclined if it is to be inclined).
    flange_back, flange_back_y : float
        Flange-back distance [m] and profile coordinate of the flange back [m].
    gauge_depth : float
        Depth below the top of rail [m] at which the gauge is measured.

    Returns
    -------
    float
        Gauge [m]. For the EN 15302 rail S-UIC 519-A with 1360 mm at y = -70 mm and 14 mm:
        1.435196 m (the gauge face 14 mm below the top lies at y = -32.402 mm).
    """
    rl = resolve_profile(rail, "rail")
    if rl.kind != "rail":
        raise InputError("rail", f"profile {rl.name!r} is a {rl.kind} profile, expected a rail")
    for name, val, lo, hi in (("flange_back", flange_back, 0.4, 2.0),
                              ("flange_back_y", flange_back_y, -0.2, 0.0),
                              ("gauge_depth", gauge_depth, 0.0, 0.03)):
        if not (np.isfinite(val) and lo <= val <= hi):
            raise InputError(name, f"{val!r} m is outside the accepted range {lo}..{hi} m")
    b = 0.5 * flange_back - flange_back_y
    return float(2.0 * (b - _rail_placement(rl, 0.0, gauge_depth)))


def _side(wheel: Profile, rail: Profile, r0: float, b: float, gauge_half: float, depth: float,
          sign: float, spacing: float, u_max: float) -> _Side:
    yp, zp = wheel.resample(spacing)
    off = _rail_placement(rail, gauge_half, depth)
    # only wheel points that can be above the rail for some |u| <= u_max (+ 5 mm for roll)
    reach = u_max + 0.005
    keep = (b + yp >= off + rail.y[0] - reach) & (b + yp <= off + rail.y[-1] + reach)
    if np.count_nonzero(keep) < 10:
        raise InputError("flange_back", f"wheel {wheel.name!r} and rail {rail.name!r} do not "
                         f"overlap laterally: check gauge, flange-back distance and profiles")
    yp, zp = yp[keep], zp[keep]
    ry = sign * (off + rail.y)
    rz = rail.z - rail.z.max()
    if sign < 0:
        ry, rz = ry[::-1], rz[::-1]
    return _Side(Y=sign * (b + yp), Z=-r0 + zp, yp=yp, rail_y=ry, rail_z=rz, sign=sign,
                 rail_offset=off, rail_dzdy=np.gradient(rz, ry))


def _lift(side: _Side, u, theta):
    """Height h of the axle centre that brings one wheel into contact, for each (u, θ).

    Returns h (N,), the index of the closest wheel point (N,), the gap matrix (N, M)
    relative to contact.
    """
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    y = u[:, None] + c * side.Y[None, :] - s * side.Z[None, :]
    z = s * side.Y[None, :] + c * side.Z[None, :]
    rz = np.interp(y, side.rail_y, side.rail_z, left=-1.0, right=-1.0)
    gap = z - rz                               # gap with the axle centre at h = 0
    k = np.argmin(gap, axis=1)
    h = -gap[np.arange(gap.shape[0]), k]
    return h, k, gap, y


def compute_contact_table(wheel_left, rail_left, *, gauge: float, r0_left: float,
                          wheel_right=None, rail_right=None, r0_right: float | None = None,
                          flange_back: float = 1.360, flange_back_y: float = -0.070,
                          inclination=None, gauge_depth: float = 0.014,
                          roll: bool = True,
                          u_max: float = 0.015, du: float = 5e-5,
                          wheel_spacing: float = 1e-4,
                          flange_angle: float = 0.5, two_point_tolerance: float = 1e-5,
                          jump_threshold: float = 1e-3,
                          curvature_window: float = CURVATURE_WINDOW,
                          max_contact_angle: float = 1.35,
                          flange_tip_margin: float = 2e-3,
                          jump_smoothing: float = 0.0,
                          units: str | None = None, z_axis: str | None = None) -> ContactTable:
    """Solve the rigid contact position problem over ``u`` in [-u_max, u_max].

    Parameters
    ----------
    wheel_left, rail_left : Profile or str
        Profiles (or shipped names "S1002"/"UIC60", or file paths). Right ones default to the
        left ones (mirrored by the geometry).
    gauge : float
        Track gauge [m] between the gauge faces at ``gauge_depth`` below the top of rail
        (e.g. 1.435).
    r0_left, r0_right : float
        Wheel radius at the taping line [m] (right defaults to left).
    flange_back : float
        Distance between the flange backs of the two wheels [m] (1.360 m standard).
    flange_back_y : float
        Profile coordinate of the flange back [m] (-0.070 m: taping line 70 mm from it, as for
        S1002 and the EN 15302 reference wheels).
    inclination : {None, "none", "1/20", "1/40"} or float
        Target rail inclination (:func:`~raildyn.contact.profiles.incline_rail`): each rail is
        rotated by the difference between it and the inclination the profile already has, so
        "1/40" on the shipped UIC60 (already canted 1:40) changes nothing and "none" un-cants
        it; a rail of unknown inclination (read from a file) is taken as upright and rotated
        by the full value. None (default): use the rails as they are.
    gauge_depth : float
        Depth below the top of rail where the gauge is measured [m] (0.014 m, EN 13848-1).
    roll : bool
        True (default): rigid wheelset, the roll θ(u) is solved so that both wheels touch at
        one axle (the thesis's position problem, §5.3.2). False: the roll is held at zero and
        each wheel is lowered vertically onto its own rail, the Δr convention with which the
        EN 15302 Annex E reference Δr functions are computed (see
        :func:`raildyn.contact.conicity.en15302_setup`). With ``roll=False`` the column
        ``theta`` is zero, ``w`` is the mean rise of the two wheels and the two wheels are at
        different heights: use such a table for Δr and conicity, not as the constraint
        Γw, Γθ of a rigid wheelset.
    u_max, du : float
        Range and step of the lateral displacement grid [m].
    wheel_spacing : float
        Resampling step of the wheel profiles [m]; contact points are refined below it by a
        parabola through the three closest points.
    flange_angle : float
        Contact angle [rad] above which a contact point counts as flange contact.
    two_point_tolerance : float
        Gap [m] under which a second contact candidate makes two-point contact.
    jump_threshold : float
        Lateral move [m] of the wheel contact point between neighbouring u that is a jump.
    curvature_window : float
        Half-length [m] of the window along each profile over which the lateral curvature is
        fitted (:meth:`~raildyn.contact.profiles.Profile.curvature`; 1.5 mm default, of the
        order of the contact-patch semi-axis).
    max_contact_angle : float
        Contact angle [rad] above which a state counts as beyond flange climb (the S1002
        flange flank is at 1.22 rad): refused.
    flange_tip_margin : float
        A contact point closer than this [m] (laterally, on the wheel profile) to the flange
        tip (lowest wheel point) means the flange crest runs on the rail head, i.e. the
        wheelset has climbed the flange (S1002 on UIC60: from |u| ≈ 27 mm): refused.
    jump_smoothing : float
        Width L [m] over which each contact-point jump is spread (0, the default: exact
        rigid table). See :func:`smooth_contact_jumps` for the blend and its justification;
        the flags (``two_point_contact_*``, ``flange_contact_*``, ``secondary_*``) and
        :meth:`ContactTable.jumps` / :meth:`ContactTable.two_point_contact` stay those of the
        rigid solution. Use 0 for conicity and for reporting the geometry; a small L
        (the simulation uses 0.1 mm) for time integration. Accepted range 0..2 mm.
    units, z_axis : {"m", "mm"}, {"up", "down"}, optional
        Length unit and z direction of plain y,z text/CSV profile files without a unit header
        (:func:`~raildyn.contact.profiles.read_xy_text`); ignored for other formats.

    Returns
    -------
    ContactTable

    Raises
    ------
    InputError
        Out-of-range set-up values; a gauge so narrow that the flanges are jammed (negative
        clearance between flange faces and gauge faces, field ``gauge``); a table range
        ``u_max`` that reaches beyond flange climb.

    Notes
    -----
    Yaw neglected (thesis §5.3.2). The roll θ for each u is found by a safeguarded Newton
    iteration on f(θ) = h_left(θ) - h_right(θ) (both wheels touching at the same axle height),
    vectorised over all u (skipped with ``roll=False``).
    """
    fmt = dict(units=units, z_axis=z_axis)
    wl = resolve_profile(wheel_left, "wheel", **fmt)
    rl = resolve_profile(rail_left, "rail", **fmt)
    wr = resolve_profile(wheel_right, "wheel", **fmt) if wheel_right is not None else wl
    rr = resolve_profile(rail_right, "rail", **fmt) if rail_right is not None else rl
    r0_right = r0_left if r0_right is None else r0_right
    for name, val, lo, hi in (("gauge", gauge, 0.5, 2.0), ("r0_left", r0_left, 0.1, 1.0),
                              ("r0_right", r0_right, 0.1, 1.0), ("flange_back", flange_back,
                                                                 0.4, 2.0),
                              ("u_max", u_max, 1e-4, 0.05), ("du", du, 1e-6, 1e-3),
                              ("gauge_depth", gauge_depth, 0.0, 0.03)):
        if not (np.isfinite(val) and lo <= val <= hi):
            raise InputError(name, f"{val!r} m is outside the accepted range {lo}..{hi} m")
    if not (np.isfinite(jump_smoothing) and 0.0 <= jump_smoothing <= 2e-3):
        raise InputError("jump_smoothing", f"{jump_smoothing!r} m: expected a width of 0 "
                         f"(exact rigid table) to 0.002 m (2 mm)")
    if not isinstance(roll, (bool, np.bool_)):
        raise InputError("roll", f"{roll!r}: expected true (rigid wheelset with roll) or false "
                         f"(roll held at zero, EN 15302 Annex E Δr convention)")
    for p, kind, nm in ((wl, "wheel", "wheel_left"), (wr, "wheel", "wheel_right"),
                        (rl, "rail", "rail_left"), (rr, "rail", "rail_right")):
        if p.kind != kind:
            raise InputError(nm, f"profile {p.name!r} is a {p.kind} profile, expected a {kind}")
    own_left, own_right = rl.inclination, rr.inclination
    if inclination is not None:
        rl = incline_rail(rl, inclination)
        rr = incline_rail(rr, inclination)
    b = 0.5 * flange_back - flange_back_y
    gh = 0.5 * gauge
    L = _side(wl, rl, r0_left, b, gh, gauge_depth, +1.0, wheel_spacing, u_max)
    R = _side(wr, rr, r0_right, b, gh, gauge_depth, -1.0, wheel_spacing, u_max)
    _check_clearance(wl, wr, rl, rr, b, gauge, gauge_depth, flange_back)

    n = int(round(u_max / du))
    u = du * np.arange(-n, n + 1)
    try:
        theta = _solve_roll(L, R, u) if roll else np.zeros_like(u)
    except AnalysisError as exc:
        raise InputError("gauge", f"{gauge!r} m with flange-back {flange_back!r} m: {exc}; "
                         f"check that the wheelset fits between the rails") from None
    hL, kL, gL, yL = _lift(L, u, theta)
    hR, kR, gR, yR = _lift(R, u, theta)

    cols = {}
    h = 0.5 * (hL + hR)
    i0 = n
    cols["theta"] = theta
    cols["w"] = h - h[i0]
    res = {}
    for S, hk, gap, yt, name in ((L, hL, gL, yL, "left"), (R, hR, gR, yR, "right")):
        res[name] = _contact_details(S, u, theta, hk, gap, yt, flange_angle, two_point_tolerance,
                                     r0_left if name == "left" else r0_right,
                                     wl if name == "left" else wr, rl if name == "left" else rr,
                                     curvature_window)
        for k, v in res[name].items():
            cols[f"{k}_{name}"] = v
        _check_beyond_climb(u, res[name], wl if name == "left" else wr, name, max_contact_angle,
                            flange_tip_margin)
    cols["delta_r"] = cols["rolling_radius_left"] - cols["rolling_radius_right"]
    events = _refine_jumps(L, R, u, theta, cols, roll, jump_threshold, two_point_tolerance)
    rigid_jumps = {side: [float(0.5 * (u[i] + u[i + 1])) for i in np.flatnonzero(
        np.abs(np.diff(cols[f"wheel_contact_y_{side}"])) > jump_threshold)]
        for side in ("left", "right")}
    smoothing = {}
    if jump_smoothing > 0.0:
        cols, windows = smooth_contact_jumps(u, cols, jump_smoothing, jump_threshold)
        smoothing = dict(
            contact_jumps_left=",".join(f"{v:.9g}" for v in rigid_jumps["left"]),
            contact_jumps_right=",".join(f"{v:.9g}" for v in rigid_jumps["right"]),
            jump_smoothing_windows=";".join(f"{a:.9g},{b:.9g}" for a, b in windows))
    attrs = dict(gauge=gauge, r0_left=r0_left, r0_right=r0_right, flange_back=flange_back,
                 flange_back_y=flange_back_y, gauge_depth=gauge_depth,
                 inclination_applied=_fmt_inclination(inclination), roll=int(bool(roll)),
                 rail_inclination_left=_fmt_inclination(rl.inclination, unknown=True),
                 rail_inclination_right=_fmt_inclination(rr.inclination, unknown=True),
                 rail_inclination_own_left=_fmt_inclination(own_left, unknown=True),
                 rail_inclination_own_right=_fmt_inclination(own_right, unknown=True),
                 curvature_window=float(curvature_window),
                 two_point_jumps_left=",".join(f"{v:.9g}" for v in events["left"]),
                 two_point_jumps_right=",".join(f"{v:.9g}" for v in events["right"]),
                 wheel_left=wl.name, wheel_right=wr.name,
                 rail_left=rl.name, rail_right=rr.name, flange_angle=flange_angle,
                 two_point_tolerance=two_point_tolerance, jump_threshold=jump_threshold,
                 axle_height_centred=float(h[i0]), yaw="neglected (thesis 5.3.2)",
                 jump_smoothing=float(jump_smoothing), **smoothing)
    profiles = {"wheel_left": (wl.y, wl.z), "wheel_right": (wr.y, wr.z),
                "rail_left": (rl.y, rl.z - rl.z.max()), "rail_right": (rr.y, rr.z - rr.z.max())}
    return ContactTable(u, cols, attrs, profiles)


#: Columns of :data:`SMOOTHED` that are strictly positive: continued on a log scale.
_POSITIVE_BLEND = ("rolling_radius_left", "rolling_radius_right",
                   "curvature_y_left", "curvature_y_right")


def _smoothstep_integral(d):
    """H(d) = ∫ S: 0 for d ≤ −1/2, d for d ≥ 1/2, ξ³ − ξ⁴/2 (ξ = d + 1/2) between, so that
    H′(d) = S(ξ) = 3ξ² − 2ξ³ (the C1 smoothstep) and H(1/2) = 1/2."""
    xi = np.clip(d + 0.5, 0.0, 1.0)
    return np.where(d >= 0.5, d, xi ** 3 - 0.5 * xi ** 4)


def smooth_contact_jumps(u, cols, width: float, jump_threshold: float):
    """Spread each contact-point jump of a rigid contact table over a width ``width`` of u.

    Across a jump between grid points u_i and u_i+1 the rigid solution moves the whole wheel
    load from one contact point (branch A, u ≤ u_i) to another (branch B, u ≥ u_i+1): contact
    angle γ, rolling radius r, lateral position e, contact points and curvatures jump, and
    w = Γw(u) = max(w_A, w_B), θ = Γθ(u) have a kink. Each branch is continued a little past
    its end (linearly, value and second-order one-sided slope at its last table point; on a
    log scale for the positive r and curvature_y), and the table is replaced by

        Γw = w_A + K H((w_B − w_A)/K),    K = (w_B′ − w_A′) L,
        q  = (1 − S) q_A + S q_B,          S = H′((w_B − w_A)/K) = 3ξ² − 2ξ³,
                                            ξ = clip((w_B − w_A)/K + 1/2, 0, 1),

    for every per-wheel column q (both wheels), θ = θ_A + K_θ H((θ_B − θ_A)/K_θ) with its
    own K_θ, Δr = r_left − r_right and curvature_x = cos γ / r recomputed from the blended
    γ and r. So Γw′ = (1 − S) w_A′ + S w_B′: the constraint slope passes monotonically from
    one branch to the other with the very weight S that blends γ, r, e (the load share of the
    new contact point), over a band of width ≈ L of u around the kink, and the table is the
    rigid one wherever S is 0 or 1. S is C1 in u, Γw and Γθ are C2 (for linear branches).
    Where the band is narrower than a grid step nothing changes (the Akima fit already
    spans one step).

    Physical justification: rigid contact (the thesis's position problem, §5.3.2) is an
    idealisation. Wheel and rail touch on an elastic patch a few mm wide (Hertz semi-axes
    ≈ 3–7 mm on the tread, 1–3 mm on the flange at wheel loads of 50–80 kN, elastic approach
    δ ≈ 0.05–0.1 mm), and around a jump both points carry load at once (two-point contact,
    thesis §3.3) while the load passes from one to the other: the resultant contact point,
    contact angle and radius move continuously, and because the load is shared the axle
    sinks less than under one patch, so the elastic Γw lies slightly above the rigid
    max(w_A, w_B) near the kink. The blend is that transfer without a multi-point elastic
    model (compare the multi-Hertzian models reviewed by Piotrowski & Chollet, Veh. Syst.
    Dyn. 43 (2005) 455–483): its Γw exceeds the rigid one by at most (3/32) |w_B′ − w_A′| L.
    For S1002 on UIC60 1:40 the tread→flange jump (|u| ≈ 6.27 mm, Γw′ 0.4 → 9.3) gives
    0.084 mm for L = 0.1 mm (0.17 mm for 0.2 mm), of the order of δ: physically small.
    The tread jumps (|u| ≈ 0.23 and 4.9 mm, ΔΓw′ ≤ 0.1) change Γw by < 2 µm. Flags of
    two-point and flange contact and the jump locations are those of the rigid table
    (the caller keeps them). Jumps of one wheel within half a band of each other (two within
    a few hundredths of a mm, as S1002 on UIC60 gives for some wheel radii and flange-back
    distances) are one transfer: from the branch before the first to the branch after the
    last, over one band.

    Parameters
    ----------
    u : ndarray
        Uniform grid of lateral displacements [m].
    cols : dict of str -> ndarray
        Table columns (as built by :func:`compute_contact_table`).
    width : float
        Transition width L [m] (> 0).
    jump_threshold : float
        Move of the wheel contact point [m] between neighbouring u that is a jump.

    Returns
    -------
    cols : dict
        A new dict: the blended columns are copies, the others the same arrays.
    windows : list of (float, float)
        First and last displacement [m] of the table points changed at each jump.

    Raises
    ------
    InputError
        ``jump_smoothing`` so wide that the transitions of two jumps overlap or reach the end
        of the table.
    """
    u = np.asarray(u, float)
    n = u.size
    du = float(u[1] - u[0])
    side_of = {}
    for side in ("left", "right"):
        for i in np.flatnonzero(np.abs(np.diff(cols[f"wheel_contact_y_{side}"])) > jump_threshold):
            side_of.setdefault(int(i), set()).add(side)
    jumps = sorted(side_of)
    m = int(np.ceil(0.5 * width / du - 1e-9))       # band half-width in grid points
    reach = m + 2                                   # points examined on each side of a jump
    apart = max(m + 3, 2 * m + 1)    # bands apart and each branch stencil outside the next band
    # jumps of one wheel within half a band of each other are one transfer of the load: from
    # the branch before the first to the branch after the last (the short branch between
    # them, narrower than the band and than the contact patch, is passed over)
    clusters = []
    for i in jumps:
        if clusters and i - clusters[-1][1] <= m and side_of[i] == side_of[clusters[-1][1]]:
            clusters[-1][1] = i
        else:
            clusters.append([i, i])
    for (_, i), (j, _) in zip(clusters[:-1], clusters[1:]):
        if j - i < apart:
            raise InputError("jump_smoothing", f"{width!r} m: the transitions of the contact "
                             f"jumps at u = {0.5 * (u[i] + u[i + 1]) * 1e3:.3f} and "
                             f"{0.5 * (u[j] + u[j + 1]) * 1e3:.3f} mm overlap; use a smaller "
                             f"width (they are {(j - i) * du * 1e3:.3f} mm apart)")
    for first, last in clusters:
        if first + 1 - reach < 2 or last + reach > n - 3:
            raise InputError("jump_smoothing", f"{width!r} m: the transition of the contact "
                             f"jump at u = {0.5 * (u[first] + u[last + 1]) * 1e3:.3f} mm "
                             f"reaches the end of the table (±{u[-1] * 1e3:.3f} mm); use a "
                             "smaller width or a larger u_max")
    out = {k: (np.array(v, float) if k in SMOOTHED else v) for k, v in cols.items()}
    windows = []
    for i, last in clusters:
        ib = last + 1                                        # first point of branch B
        lo, hi = i + 1 - reach, last + reach                 # points i-reach+1 .. last+reach
        uu = u[lo:hi + 1]
        before = uu <= u[i]
        after = uu >= u[ib]
        between = ~before & ~after

        def branches(name):
            q = np.asarray(cols[name], float)
            log = name in _POSITIVE_BLEND and np.all(q[i - 2:i + 1] > 0) and np.all(
                q[ib:ib + 3] > 0)
            f = np.log if log else (lambda v: v)
            qa, qb = f(q[i - 2:i + 1]), f(q[ib:ib + 3])
            da = (3.0 * qa[2] - 4.0 * qa[1] + qa[0]) / (2.0 * du)
            db = (-3.0 * qb[0] + 4.0 * qb[1] - qb[2]) / (2.0 * du)
            cur = f(q[lo:hi + 1])
            A = np.where(before, cur, qa[2] + da * (uu - u[i]))
            B = np.where(after, cur, qb[0] + db * (uu - u[ib]))
            return A, B, da, db, log

        wA, wB, dwa, dwb, _ = branches("w")
        K = (dwb - dwa) * width
        if not K > 0.0:              # rigid Γw = max of the branches: its slope rises
            continue
        d = (wB - wA) / K
        xi = np.clip(d + 0.5, 0.0, 1.0)
        S = xi * xi * (3.0 - 2.0 * xi)
        changed = (xi > 0.0) & (xi < 1.0)
        if not np.any(changed):
            continue
        sl = slice(lo, hi + 1)
        out["w"][sl] = np.where(changed, wA + K * _smoothstep_integral(d), out["w"][sl])
        tA, tB, dta, dtb, _ = branches("theta")
        Kt = (dtb - dta) * width
        if abs(Kt) > 1e-12 * abs(K):
            th = tA + Kt * _smoothstep_integral((tB - tA) / Kt)
        else:
            th = (1.0 - S) * tA + S * tB
        out["theta"][sl] = np.where(changed, th, out["theta"][sl])
        for name in SMOOTHED:
            if name in ("w", "theta", "delta_r") or name.startswith("curvature_x"):
                continue
            A, B, _, _, log = branches(name)
            q = (1.0 - S) * A + S * B
            out[name][sl] = np.where(changed, np.exp(q) if log else q, out[name][sl])
        for side in ("left", "right"):
            g, r = out[f"contact_angle_{side}"][sl], out[f"rolling_radius_{side}"][sl]
            out[f"curvature_x_{side}"][sl] = np.where(changed, np.cos(g) / r,
                                                      out[f"curvature_x_{side}"][sl])
        out["delta_r"][sl] = np.where(changed, out["rolling_radius_left"][sl]
                                      - out["rolling_radius_right"][sl], out["delta_r"][sl])
        k = np.flatnonzero(changed)
        if np.any(between & ~changed):
            raise InputError("jump_smoothing", f"{width!r} m: the contact jumps at u = "
                             f"{u[i] * 1e3:.3f} … {u[ib] * 1e3:.3f} mm are too far apart to "
                             "be blended as one; use a larger width")
        if changed[0] or changed[-1]:
            raise AnalysisError(f"contact jump at u = {0.5 * (u[i] + u[i + 1]):.6g} m: the "
                                f"smoothing band of width {width!r} m is wider than expected "
                                f"(branch slopes {dwa:.4g}, {dwb:.4g})")
        windows.append((float(uu[k[0]]), float(uu[k[-1]])))
    return out, windows


def _fmt_inclination(value, unknown: bool = False) -> str:
    """'none', '1/20', '1/40' or the tangent as text; None -> 'none' (or 'unknown')."""
    if value is None:
        return "unknown" if unknown else "none"
    t = parse_inclination(value)
    for name, v in (("none", 0.0), ("1/20", 1 / 20), ("1/40", 1 / 40)):
        if abs(t - v) < 1e-12:
            return name
    return f"{t:.6g}"


def _flange_face_y(wheel: Profile, height: float = 0.010):
    """Profile y [m] of the flange face ``height`` below the taping line (EN 13715: 10 mm);
    None for a wheel without a flange that deep."""
    k_tip = int(np.argmin(wheel.z))
    if wheel.z[k_tip] > -height:
        return None
    yy, zz = wheel.y[k_tip:], wheel.z[k_tip:]
    k = np.flatnonzero(zz >= -height)
    if k.size == 0 or k[0] == 0:
        return float(wheel.y[k_tip])
    j = int(k[0])
    return float(np.interp(-height, [zz[j - 1], zz[j]], [yy[j - 1], yy[j]]))


def _check_clearance(wl, wr, rl, rr, b, gauge, depth, flange_back):
    """Refuse a set-up whose flanges do not fit between the rails (negative clearance)."""
    yl, yr = _flange_face_y(wl), _flange_face_y(wr)
    if yl is None or yr is None:
        return
    faces = (b + yl) + (b + yr)
    clearance = gauge - faces
    if clearance < 0.0:
        raise InputError("gauge", f"{gauge!r} m is narrower than the wheelset: the flange faces "
                         f"(10 mm below the taping line) are {faces:.5g} m apart with flange-back "
                         f"{flange_back!r} m, a clearance of {clearance * 1e3:.1f} mm; the "
                         f"flanges would be jammed. Increase the gauge or reduce the "
                         f"flange-back distance")


def _check_beyond_climb(u, res, wheel: Profile, side: str, max_angle: float, margin: float):
    """Refuse a table that reaches flange climb (contact on the flange tip or too steep)."""
    y_tip = float(wheel.y[int(np.argmin(wheel.z))])
    on_tip = res["wheel_contact_y"] < y_tip + margin
    if wheel.z.min() > -0.010:            # no flange (10 mm or deeper): no flange tip to climb
        on_tip = np.zeros_like(on_tip)
    bad = (res["contact_angle"] > max_angle) | on_tip
    if np.any(bad):
        k = np.flatnonzero(bad)
        i = k[np.argmin(np.abs(u[k]))]
        raise InputError("u_max", f"{float(np.max(np.abs(u))):.4g} m (--umax) reaches beyond flange "
                         f"climb: at u = {u[i] * 1e3:.2f} mm the {side} wheel touches at "
                         f"{res['wheel_contact_y'][i] * 1e3:.2f} mm on its profile (flange tip at "
                         f"{y_tip * 1e3:.2f} mm), contact angle {res['contact_angle'][i]:.3f} rad "
                         f"(limit {max_angle:g}): the wheelset derails there. Use a smaller "
                         f"u_max (|u| < {abs(u[i]) * 1e3:.2f} mm)")


def _region_gaps(S: _Side, u, theta, region):
    """Smallest gap [m] of one wheel inside and outside ``region`` (N, M) at (u, θ)."""
    h, _, gap, _ = _lift(S, u, theta)
    g = gap + h[:, None]
    return np.where(region, g, np.inf).min(axis=1), np.where(region, np.inf, g).min(axis=1), g


def _refine_jumps(L: _Side, R: _Side, u, theta, cols, roll, thr, tol, n_iter: int = 24,
                  n_scan: int = 32):
    """Displacements u* [m] of two-point contact at the contact jumps, per side.

    For each jump between grid points u_i, u_i+1 the wheel points are split into those closer
    to the old contact point and those closer to the new one; u* is where the two regions
    have equal gap (bisection in u, roll re-solved at every trial). u* is a two-point contact
    when both gaps are below ``tol`` there and the two points are at least 2 mm apart on the
    wheel (the criterion of the table's ``two_point_contact`` columns).
    """
    out = {"left": [], "right": []}
    for S, name in ((L, "left"), (R, "right")):
        yw = cols[f"wheel_contact_y_{name}"]
        k = np.flatnonzero(np.abs(np.diff(yw)) > thr)
        if k.size == 0:
            continue
        ya, yb = yw[k][:, None], yw[k + 1][:, None]
        region = np.abs(S.yp[None, :] - ya) < np.abs(S.yp[None, :] - yb)
        lo, hi = u[k].copy(), u[k + 1].copy()
        for _ in range(n_iter):
            mid = 0.5 * (lo + hi)
            th = _solve_roll(L, R, mid) if roll else np.zeros_like(mid)
            ga, gb, _ = _region_gaps(S, mid, th, region)
            lo = np.where(ga <= gb, mid, lo)
            hi = np.where(ga <= gb, hi, mid)
        us = 0.5 * (lo + hi)
        th = _solve_roll(L, R, us) if roll else np.zeros_like(us)
        ga, gb, g = _region_gaps(S, us, th, region)
        for j in range(us.size):
            ia = int(np.argmin(np.where(region[j], g[j], np.inf)))
            ib = int(np.argmin(np.where(region[j], np.inf, g[j])))
            if max(ga[j], gb[j]) < tol and abs(S.yp[ia] - S.yp[ib]) >= 2e-3:
                out[name].append(float(us[j]))
        # a jump can also pass through a short two-point window next to a conformal band
        # (S1002 flange root -> flank): scan each jump interval on a sub-grid of n_scan points
        frac = (np.arange(n_scan) + 1.0) / (n_scan + 1.0)
        uu = (u[k][:, None] + frac[None, :] * (u[k + 1] - u[k])[:, None]).ravel()
        th = _solve_roll(L, R, uu) if roll else np.zeros_like(uu)
        h, _, gap, yt = _lift(S, uu, th)
        flags = _two_point_flags(S, gap + h[:, None], yt, tol)
        out[name].extend(float(v) for v in uu[flags])
        out[name].sort()
    return out


def _two_point_flags(S: _Side, g, yt, tol):
    """Two-point contact of one wheel for gap rows ``g`` (N, M) >= 0 (as in the table)."""
    M = g.shape[1]
    k = np.argmin(g, axis=1)
    spacing = S.yp[1] - S.yp[0]
    far = np.abs(np.arange(M)[None, :] - k[:, None]) * spacing >= 2e-3
    locmin = np.zeros_like(g, dtype=bool)
    locmin[:, 1:-1] = (g[:, 1:-1] <= g[:, :-2]) & (g[:, 1:-1] <= g[:, 2:])
    on_rail = (yt >= S.rail_y[0]) & (yt <= S.rail_y[-1])
    cand = np.where(far & locmin & on_rail, g, np.inf)
    return cand.min(axis=1) < tol


def _solve_roll(L: _Side, R: _Side, u, tol: float = 1e-10, max_iter: int = 80):
    """Roll θ(u) with both wheels in contact: f(θ) = h_left - h_right = 0.

    Safeguarded Newton (bisection when the step leaves the bracket), iterating only on the
    displacements not yet converged. f decreases with θ (rolling raises the left wheel).
    """
    theta = np.zeros_like(u)
    lo = np.full_like(u, -0.1)
    hi = np.full_like(u, 0.1)
    act = np.arange(u.size)
    for _ in range(max_iter):
        ua, th = u[act], theta[act]
        hL, kL, _, yL = _lift(L, ua, th)
        hR, kR, _, yR = _lift(R, ua, th)
        f = hL - hR
        done = np.abs(f) < tol
        lo[act] = np.where(f > 0, th, lo[act])
        hi[act] = np.where(f <= 0, th, hi[act])
        rows = np.arange(act.size)
        dL = _dh_dtheta(L, ua, th, kL, yL[rows, kL])
        dR = _dh_dtheta(R, ua, th, kR, yR[rows, kR])
        df = dL - dR
        with np.errstate(divide="ignore", invalid="ignore"):
            step = th - f / df
        la, ha = lo[act], hi[act]
        bad = ~np.isfinite(step) | (step <= la) | (step >= ha) | (df >= 0)
        theta[act] = np.where(done, th, np.where(bad, 0.5 * (la + ha), step))
        act = act[~done]
        if act.size == 0:
            return theta
    raise AnalysisError(f"contact position problem did not converge at {act.size} "
                        f"displacements (first u = {u[act[0]]:.4g} m)")


def _dh_dtheta(S: _Side, u, theta, k, y_contact):
    """Derivative of the contact height h of one wheel with respect to the roll θ."""
    slope = _rail_slope(S, y_contact)
    z = np.sin(theta) * S.Y[k] + np.cos(theta) * S.Z[k]
    return -((y_contact - u) + slope * z)


def _rail_slope(S: _Side, y):
    """dz/dy of the rail in the track frame at track lateral position y."""
    return np.interp(y, S.rail_y, S.rail_dzdy)


def _contact_details(S: _Side, u, theta, h, gap, yt, flange_angle, tol, r0, wheel, rail,
                     curvature_window):
    """Contact point, angle, radius, curvatures and second-contact data of one wheel."""
    N, M = gap.shape
    g = gap + h[:, None]          # >= 0, zero at contact
    rows = np.arange(N)
    k = np.argmin(g, axis=1)
    k = np.clip(k, 1, M - 2)
    g0, g1, g2 = g[rows, k - 1], g[rows, k], g[rows, k + 1]
    den = g0 - 2.0 * g1 + g2
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(den > 0, 0.5 * (g0 - g2) / den, 0.0)
    frac = np.clip(frac, -0.5, 0.5)
    yp = np.interp(k + frac, np.arange(M), S.yp)            # contact on the wheel profile
    y_track = yt[rows, k] + frac * (yt[rows, np.minimum(k + 1, M - 1)] - yt[rows, k])
    slope_track = _rail_slope(S, y_track)
    # contact angle: in profile coordinates of the rail (y to the field side)
    gamma = np.arctan(S.sign * slope_track)
    rail_y = S.sign * y_track - S.rail_offset
    zw = wheel.spline(yp)
    r = r0 - zw
    e = np.abs(S.Y[k] + frac * (S.Y[k + 1] - S.Y[k]))
    # lateral curvatures (window fit, Profile.curvature): the wheel material lies above its
    # profile, so the wheel is convex towards the rail where z'' > 0 (flange tip); the rail
    # material lies below, so the rail is convex where z'' < 0 (crown)
    kw = wheel.curvature(yp, curvature_window)
    kr = -rail.curvature(rail_y, curvature_window)
    out = dict(contact_angle=gamma, rolling_radius=r, lateral_distance=e, wheel_contact_y=yp,
               rail_contact_y=rail_y, curvature_x=np.cos(gamma) / r, curvature_y=kw + kr)
    # second contact candidate: best local minimum of the gap at least 2 mm away on the wheel
    spacing = S.yp[1] - S.yp[0]
    far = np.abs(np.arange(M)[None, :] - k[:, None]) * spacing >= 2e-3
    locmin = np.zeros_like(g, dtype=bool)
    locmin[:, 1:-1] = (g[:, 1:-1] <= g[:, :-2]) & (g[:, 1:-1] <= g[:, 2:])
    on_rail = (yt >= S.rail_y[0]) & (yt <= S.rail_y[-1])   # wheel points above the rail
    cand = np.where(far & locmin & on_rail, g, np.inf)
    k2 = np.argmin(cand, axis=1)
    g2nd = cand[rows, k2]
    y2t = yt[rows, k2]
    gamma2 = np.arctan(S.sign * _rail_slope(S, y2t))
    has2 = np.isfinite(g2nd)
    out["secondary_gap"] = np.where(has2, g2nd, np.nan)
    out["secondary_contact_angle"] = np.where(has2, gamma2, np.nan)
    out["secondary_wheel_contact_y"] = np.where(has2, S.yp[k2], np.nan)
    two = has2 & (g2nd < tol)
    out["two_point_contact"] = two
    out["flange_contact"] = (gamma > flange_angle) | (two & (gamma2 > flange_angle))
    return out
