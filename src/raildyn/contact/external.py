"""Contact tables computed by other tools, read with the spline their tool uses.

A comparison with another code is like with like only if both see the same contact geometry:
raildyn's own tables (:mod:`raildyn.contact.geometry`) depend on set-up data (gauge,
flange-back distance, profile digitisation) that other codes do not always state, and a few
millimetres of flangeway change the conicity by a large factor (``docs/findings.md``). This
module reads such tables as they are.

Formats
-------
``dytsi-rsgeo``: the ``RSGEO.dat`` tables of DYTSI (DYnamics Train SImulator, Technical
University of Denmark, LGPL-3.0). A line ``#``, a header line of 13 quoted names, then rows of
13 numbers over the wheelset lateral displacement y [m] on a uniform grid, one contact point
per wheel, for the left wheel at +y (the right one is the same table at −y: symmetric
profiles). Columns (SI): y, normal force N0 [N] at the nominal penetration, contact angle δ
[rad], Hertz semi-axes a0, b0 [m], lateral position of the contact point on the wheel from the
wheelset centre a_w [m], rolling radius r [m], Kalker's C11, C22, C23 [-], rail contact height
[m] (unused by DYTSI), penetration q0 [m], and a last column DYTSI overwrites. DYTSI
interpolates every column with a natural cubic spline in y (GSL ``cspline``); so does
:meth:`ExternalContactTable.__call__`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from .geometry import ContactTable

__all__ = ["ExternalContactTable", "ExternalRigidTable", "read_external_table",
           "rigid_contact_table", "hertz_curvatures", "DYTSI_RSGEO_COLUMNS", "FORMATS"]

DYTSI_RSGEO_COLUMNS = ("y", "normal_force", "contact_angle", "semi_axis_a", "semi_axis_b",
                       "wheel_contact_lateral", "rolling_radius", "c11", "c22", "c23",
                       "rail_contact_z", "penetration", "unused")
"""Names (and order) of the 13 columns of a DYTSI ``RSGEO.dat`` table (module docstring)."""


@dataclass(frozen=True, eq=False)
class ExternalContactTable:
    """A contact table of another tool over the wheelset lateral displacement.

    Attributes
    ----------
    u : ndarray
        Wheelset lateral displacement [m], uniform and increasing (positive to the left).
    data : dict of str → ndarray
        The left wheel's columns at ``u`` (SI units, module docstring); the right wheel's are
        the same columns at −u.
    source : str
    tool : str
        Format name (:data:`FORMATS`).
    """

    u: np.ndarray
    data: dict
    source: str = ""
    tool: str = ""
    _splines: dict = field(default_factory=dict, repr=False)

    def __call__(self, u, name: str, derivative: int = 0, side: str = "left"):
        """Column ``name`` of the ``side`` wheel at ``u`` [m] by the tool's spline (a natural
        cubic spline), or its ``derivative``-th derivative in u."""
        from scipy.interpolate import CubicSpline
        if name not in self.data or name == "y":
            raise InputError("name", f"got {name!r}; expected one of "
                             f"{', '.join(k for k in self.data if k != 'y')}")
        if side not in ("left", "right"):
            raise InputError("side", f"got {side!r}; expected 'left' or 'right'")
        u = np.asarray(u, float)
        x = u if side == "left" else -u
        if np.any(x < self.u[0] - 1e-12) or np.any(x > self.u[-1] + 1e-12):
            raise InputError("u", f"outside the table's range [{self.u[0]:.4g}, "
                             f"{self.u[-1]:.4g}] m")
        if name not in self._splines:
            self._splines[name] = CubicSpline(self.u, self.data[name], bc_type="natural")
        value = self._splines[name](x, nu=derivative)
        # d/du of a right-wheel quantity read at −u changes sign with each derivative
        return value if side == "left" else value * (-1.0) ** derivative

    def delta_r(self, u) -> np.ndarray:
        """Rolling-radius difference Δr = r_left − r_right = r(u) − r(−u) [m]."""
        return self(u, "rolling_radius") - self(u, "rolling_radius", side="right")

    def symmetric_range(self) -> np.ndarray:
        """The grid points u with −u also in the table (where Δr is defined)."""
        lim = min(-self.u[0], self.u[-1])
        return self.u[(self.u >= -lim - 1e-12) & (self.u <= lim + 1e-12)]

    def equivalent_conicity(self, amplitudes=None):
        """EN 15302 equivalent conicity of the table's Δr
        (:func:`raildyn.contact.conicity.equivalent_conicity_en15302`), e0 and r0 from the
        centred contact (the wavelength only)."""
        from .conicity import equivalent_conicity_en15302
        u = self.symmetric_range()
        e0 = float(self(0.0, "wheel_contact_lateral"))
        r0 = float(self(0.0, "rolling_radius"))
        return equivalent_conicity_en15302(u, self.delta_r(u), amplitudes, e0=e0, r0=r0)


def _read_dytsi_rsgeo(path: Path) -> ExternalContactTable:
    src = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("", "not a text file", source=src) from None
    rows, lines = [], []
    header_seen = False
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        if not header_seen and s.startswith('"'):
            header_seen = True
            if len(s.split()) != len(DYTSI_RSGEO_COLUMNS):
                raise InputError(f"line {lineno}", f"header has {len(s.split())} names; a DYTSI "
                                 f"RSGEO table has {len(DYTSI_RSGEO_COLUMNS)}", source=src)
            continue
        if not header_seen:
            raise InputError(f"line {lineno}", "data before a header line of quoted column "
                             "names: no header, not a DYTSI RSGEO table", source=src)
        parts = s.split()
        if len(parts) != len(DYTSI_RSGEO_COLUMNS):
            raise InputError(f"line {lineno}", f"has {len(parts)} numbers; a DYTSI RSGEO table "
                             f"has {len(DYTSI_RSGEO_COLUMNS)} per row", source=src)
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise InputError(f"line {lineno}", "holds a value that is not a number",
                             source=src) from None
        if not all(np.isfinite(vals)):
            raise InputError(f"line {lineno}", "holds a non-finite value", source=src)
        rows.append(vals)
        lines.append(lineno)
    if not header_seen:
        raise InputError("", "no header line of quoted column names: not a DYTSI RSGEO table",
                         source=src)
    if len(rows) < 4:
        raise InputError("", f"{len(rows)} data rows; a table needs at least 4", source=src)
    data = np.asarray(rows)
    u = data[:, 0]
    du = np.diff(u)
    if np.any(du <= 0):
        k = int(np.argmax(du <= 0)) + 1
        raise InputError(f"line {lines[k]}", f"y = {u[k]:g} m does not increase", source=src)
    if np.ptp(du) > 1e-6 * du.mean():
        k = int(np.argmax(np.abs(du - du.mean()) > 1e-6 * du.mean())) + 1
        raise InputError(f"line {lines[k]}", f"non-uniform y step ({du[k - 1]:g} m against "
                         f"the mean {du.mean():g} m)", source=src)
    if not u[0] < 0.0 < u[-1]:
        raise InputError("", f"y covers {u[0]:g} … {u[-1]:g} m; a table must span the centred "
                         "position", source=src)
    for name in ("normal_force", "semi_axis_a", "semi_axis_b", "rolling_radius",
                 "penetration"):
        col = data[:, DYTSI_RSGEO_COLUMNS.index(name)]
        if np.any(col <= 0):
            k = int(np.argmax(col <= 0))
            raise InputError(f"line {lines[k]}", f"{name} = {col[k]:g}; expected > 0",
                             source=src)
    cols = {name: np.ascontiguousarray(data[:, i]) for i, name in
            enumerate(DYTSI_RSGEO_COLUMNS) if name != "unused"}
    return ExternalContactTable(u=cols["y"], data=cols, source=path.name, tool="dytsi-rsgeo")


FORMATS = {"dytsi-rsgeo": _read_dytsi_rsgeo}
"""Readers by format name."""


def read_external_table(path, format: str = "dytsi-rsgeo") -> ExternalContactTable:
    """Read a contact table computed by another tool.

    Parameters
    ----------
    path : str or Path
    format : str
        One of :data:`FORMATS` (``"dytsi-rsgeo"``: module docstring).

    Returns
    -------
    ExternalContactTable
    """
    if format not in FORMATS:
        raise InputError("format", f"got {format!r}; expected one of {', '.join(FORMATS)}")
    p = Path(path)
    if not p.is_file():
        raise InputError("", f"{str(p)!r} is not a file (not found, or a folder)")
    return FORMATS[format](p)


# -- the kernel's rigid-contact table from another tool's table ---------------------------------
class ExternalRigidTable(ContactTable):
    """A :class:`~raildyn.contact.geometry.ContactTable` made from another tool's table
    (:func:`rigid_contact_table`): the same columns, evaluated by that tool's spline (its
    piecewise cubics are the table's ``spline``) instead of raildyn's Akima smoothing."""

    @property
    def spline(self):
        """The piecewise cubics of every :data:`~raildyn.contact.geometry.SMOOTHED` column
        (``scipy.interpolate.PPoly``, built by :func:`rigid_contact_table`)."""
        return self._splines["all"]


def _reflected(c, dx):
    """Coefficients (4, n) of q(t) = p(dx − t) for the cubics p (highest power first) on
    intervals of width dx: the right wheel's column at u from the left wheel's at −u."""
    a, b, cc, d = c
    return np.array([-a, 3.0 * a * dx + b, -(3.0 * a * dx + 2.0 * b) * dx - cc,
                     ((a * dx + b) * dx + cc) * dx + d])


def hertz_curvatures(a, b, normal_force, combined_modulus):
    """Relative curvatures (2A, 2B) [1/m] that give the Hertz ellipse (a, b) under the normal
    force N with the combined modulus E* (the inverse of
    :func:`raildyn.contact.hertz.hertz_contact`).

    Parameters
    ----------
    a, b : float
        Semi-axes in the rolling and lateral directions [m], > 0.
    normal_force : float
        N [N], > 0.
    combined_modulus : float
        E* [Pa] as the kernel uses it, E / (2 (1 − ν²)).

    Returns
    -------
    curvature_x, curvature_y : float
        2A and 2B [1/m] (the columns ``curvature_x_*``, ``curvature_y_*`` of a
        :class:`~raildyn.contact.geometry.ContactTable`: A = curvature_x / 2).

    Notes
    -----
    With g = min(a, b)/max(a, b) Hertz's relation gives the curvature ratio min(A, B)/max(A, B)
    = (K − E)/(E/g² − K) (K, E the complete elliptic integrals of modulus e² = 1 − g²) and
    c³ = a b sqrt(ab) = 3 N ρ E / (4 π E* sqrt(g)) gives ρ = 2/(A + B); the larger curvature is
    across the shorter semi-axis (Johnson, *Contact Mechanics*, 1985, §4.2; the equations of
    :mod:`raildyn.contact.hertz`). Hertz's ellipse then scales as (N/N0)^{1/3}: a table's a0,
    b0 at N0 give a = a0 (N/N0)^{1/3}, b = b0 (N/N0)^{1/3} at any N, DYTSI's law.
    """
    import math

    from .hertz import _curvature_ratio_of_g, _elliptic
    g = min(a, b) / max(a, b)
    _, e = _elliptic(g)
    ratio = _curvature_ratio_of_g(g)
    c3 = (a * b) ** 1.5
    rho = 4.0 * math.pi * combined_modulus * math.sqrt(g) * c3 / (3.0 * normal_force * e)
    big = (2.0 / rho) / (1.0 + ratio)
    A, B = (big, ratio * big) if a < b else (ratio * big, big)
    return 2.0 * A, 2.0 * B


def rigid_contact_table(table: ExternalContactTable, young_modulus: float,
                        poisson_ratio: float) -> ExternalRigidTable:
    """The topology and Talgo kernels' contact table (the columns of
    :data:`raildyn.contact.geometry.SMOOTHED`) from another tool's one-point table.

    Parameters
    ----------
    table : ExternalContactTable
        A ``dytsi-rsgeo`` table (:func:`read_external_table`).
    young_modulus : float
        E [Pa] of the run (with ν it sets the kernel's E* = E / (2 (1 − ν²)), against which
        the Hertz curvatures are fitted).
    poisson_ratio : float
        ν [-].

    Returns
    -------
    ExternalRigidTable
        On the part of the table's grid symmetric about u = 0 (the right wheel reads the table
        at −u); its spline is the tool's natural cubic spline of each column, exactly (the
        right wheel's cubics are the left wheel's reflected, :func:`_reflected`).

    Notes
    -----
    Columns taken as they are (left wheel at u, right wheel at −u): contact angle γ = δ,
    rolling radius r, lateral distance e = a_w; Δr = r(u) − r(−u). The wheel and rail contact
    positions (plots only) are a_w − 0.75 m (DYTSI's ``BJA(2)``) and u + a_w − 0.75 m.

    Derived, because a one-point table of an elastic-contact code does not give them:

    * **Γw, Γθ** (the rise and roll of a rigid wheelset, which the kernels eliminate): the
      normal velocity of each contact point is zero,
      −sin γL (du + rL dθ) + cos γL (dw + eL dθ) = 0 and
      sin γR (du + rR dθ) + cos γR (dw − eR dθ) = 0, so that
      Γθ′ = (tan γL + tan γR) / (eL + eR − rL tan γL − rR tan γR) and
      Γw′ = tan γL + (rL tan γL − eL) Γθ′ at each node, integrated from Γw(0) = Γθ(0) = 0 (the
      exact integral of the natural cubic spline of the node slopes); the columns are the
      cubic Hermite interpolants of (Γ, Γ′) at the nodes, so the kernel's Γ′ is the slope
      the contact angles give. DYTSI itself keeps z and φ free with its elastic normal force
      (docs/findings.md lists the difference).
    * **curvatures** (the kernel computes Hertz's ellipse from them): the curvatures that give
      the table's semi-axes a0, b0 under its normal force N0 with the run's E*
      (:func:`hertz_curvatures`), a natural cubic spline of their node values; so the kernel's
      ellipse is a0 (N/N0)^{1/3}, b0 (N/N0)^{1/3} at the nodes, DYTSI's law.

    Not taken: the table's Kalker coefficients C11, C22, C23 (the kernel takes Kalker's from
    raildyn's table at a/b and ν; docs/findings.md gives the difference), N0 and q0 (DYTSI's
    elastic normal force; the kernels' normal forces are the rigid contact's multipliers).
    """
    from scipy.interpolate import CubicHermiteSpline, CubicSpline, PPoly

    from .geometry import SMOOTHED
    if table.tool != "dytsi-rsgeo":
        raise InputError("format", f"got {table.tool!r}; a kernel table is made from "
                         "'dytsi-rsgeo' tables")
    E = float(young_modulus)
    nu = float(poisson_ratio)
    if not (E > 0.0 and 0.0 <= nu < 0.5):
        raise InputError("young_modulus", f"got E = {E!r} Pa, ν = {nu!r}; expected E > 0, "
                         "0 <= ν < 0.5")
    estar = E / (2.0 * (1.0 - nu * nu))
    u_all = table.u
    dx = float(np.mean(np.diff(u_all)))
    # the symmetric part of the grid: nodes ±k dx, k = 0 … K
    i0 = int(np.argmin(np.abs(u_all)))
    K = min(i0, u_all.size - 1 - i0)
    sl = slice(i0 - K, i0 + K + 1)
    u = dx * np.arange(-K, K + 1)
    n_int = 2 * K
    cols = {}

    def tool_cubics(values):
        """(left, right) cubic coefficients (4, n_int) on u's intervals of the tool's natural
        cubic spline of ``values`` (on the whole table)."""
        c = CubicSpline(u_all, values, bc_type="natural").c[:, i0 - K:i0 + K]
        return c, _reflected(c[:, ::-1], dx)

    for mine, theirs in (("contact_angle", "contact_angle"), ("rolling_radius",
                         "rolling_radius"), ("lateral_distance", "wheel_contact_lateral")):
        cols[f"{mine}_left"], cols[f"{mine}_right"] = tool_cubics(table.data[theirs])
    cols["delta_r"] = cols["rolling_radius_left"] - cols["rolling_radius_right"]
    off = np.zeros((4, n_int))
    off[3] = -0.75
    cols["wheel_contact_y_left"] = cols["lateral_distance_left"] + off
    cols["wheel_contact_y_right"] = cols["lateral_distance_right"] + off
    lin = np.zeros((4, n_int))
    lin[2] = 1.0
    lin[3] = u[:-1]
    cols["rail_contact_y_left"] = cols["lateral_distance_left"] + off + lin
    cols["rail_contact_y_right"] = cols["lateral_distance_right"] + off - lin
    # curvatures from the semi-axes at the nodes (left wheel at u = node, right at −u)
    a0, b0, N0 = (table.data[k] for k in ("semi_axis_a", "semi_axis_b", "normal_force"))
    cx = np.empty(u_all.size)
    cy = np.empty(u_all.size)
    for i in range(u_all.size):
        cx[i], cy[i] = hertz_curvatures(a0[i], b0[i], N0[i], estar)
    cols["curvature_x_left"], cols["curvature_x_right"] = tool_cubics(cx)
    cols["curvature_y_left"], cols["curvature_y_right"] = tool_cubics(cy)
    # rigid rise and roll from the contact angles at the nodes
    node = {}
    for k in ("contact_angle", "rolling_radius", "lateral_distance"):
        src = table.data["wheel_contact_lateral" if k == "lateral_distance" else k][sl]
        node[k + "_left"], node[k + "_right"] = src, src[::-1]
    tL = np.tan(node["contact_angle_left"])
    tR = np.tan(node["contact_angle_right"])
    den = (node["lateral_distance_left"] + node["lateral_distance_right"]
           - node["rolling_radius_left"] * tL - node["rolling_radius_right"] * tR)
    if np.any(den <= 0.0):
        k = int(np.argmax(den <= 0.0))
        raise InputError("contact_table", f"at u = {u[k] * 1e3:.2f} mm the contact angles "
                         f"({node['contact_angle_left'][k]:.3f}, "
                         f"{node['contact_angle_right'][k]:.3f} rad) leave no rigid roll "
                         "(eL + eR <= rL tan γL + rR tan γR): beyond flange climb")
    th1 = (tL + tR) / den
    w1 = tL + (node["rolling_radius_left"] * tL - node["lateral_distance_left"]) * th1
    for name, slope in (("w", w1), ("theta", th1)):
        val = CubicSpline(u, slope, bc_type="natural").antiderivative()(u)
        val = val - val[K]
        cols[name] = CubicHermiteSpline(u, val, slope).c
    c = np.ascontiguousarray(np.stack([cols[k] for k in SMOOTHED], axis=2))
    pp = PPoly(c, u, extrapolate=True)
    data = {k: pp(u)[:, j] for j, k in enumerate(SMOOTHED)}
    flange = {s: data[f"contact_angle_{s}"] > np.radians(45.0) for s in ("left", "right")}
    for s in ("left", "right"):
        data[f"flange_contact_{s}"] = flange[s]
        data[f"two_point_contact_{s}"] = np.zeros(u.size, bool)
        data[f"secondary_gap_{s}"] = np.full(u.size, np.nan)
        data[f"secondary_contact_angle_{s}"] = np.full(u.size, np.nan)
        data[f"secondary_wheel_contact_y_{s}"] = np.full(u.size, np.nan)
    r0 = float(table(0.0, "rolling_radius"))
    attrs = {"source": table.source, "format": table.tool, "r0_left": r0, "r0_right": r0,
             "young_modulus": E, "poisson_ratio": nu, "flange_angle": np.radians(45.0),
             "jump_threshold": float("inf"), "jump_smoothing": 0.0,
             "rise_roll": "rigid, from the contact angles (raildyn.contact.external)"}
    out = ExternalRigidTable(u=u, data=data, attrs=attrs)
    out._splines["all"] = pp
    return out
