"""Kalker's linear theory of rolling contact: creepage coefficients C_ij and f_ij.

Kalker's coefficients C11, C22, C23, C33 (dimensionless) depend on the ellipse ratio a/b
(a = semi-axis in the rolling direction, b = lateral) and Poisson's ratio ν. The table shipped in
``raildyn/data/tables/kalker_creep_coefficients.csv`` (Kalker 1990, Table E.3; provenance in the
README beside it) is interpolated with the rule of CONTACT's ``linrol`` routine:

* linear interpolation in g = min(a/b, b/a) within the branch a <= b or a > b;
* in ν, a parabola through the three tabulated ν = 0, 0.25, 0.5 values of **1/C**;
* g < 0.1: Kalker's asymptotes (as coded in CONTACT ``linrol``) for C11, C22, C23, each scaled
  by the constant that makes it equal the table's g = 0.1 row there, C(g) = C_asym(g) ·
  C_table(0.1)/C_asym(0.1). The unscaled asymptotes differ from the g = 0.1 row by up to
  5 % (C23 -5.3 %, C11 -3.7 % at ν = 0.28), a jump that a time integrator would see as a
  discontinuous right-hand side; scaled, the coefficients are continuous in a/b and follow
  the asymptotic g-dependence below 0.1, carrying the g = 0.1 row's few-% offset from the
  asymptote down to g -> 0 (a choice within that accuracy of the asymptotes). C33 has no
  verified asymptote in the shipped sources: for a < b it follows the 1/g law of Kalker's
  asymptote C33 ~ π²/(16(1-ν)g) scaled to the g = 0.1 row, for a > b it is held at the g = 0.1 row.

The C33 column of the table is marked unverified (see the README of the table).

The creep coefficients (thesis §3.3.3.1) are

    f11 = k G a b C11,  f22 = k G a b C22,  f23 = k G (ab)^{3/2} C23,  f33 = k G (ab)^2 C33

with k a correction factor (1.0 = Kalker's theory; 0.7 is the usual value in railway vehicle
dynamics simulations, thesis §5.4.3 citing its ref. [91]).

The ``*_nb`` functions are ``numba.njit`` compiled and can be called from compiled kernels; the
public Python functions validate their input and raise :class:`raildyn.errors.InputError`.
"""

from __future__ import annotations

import csv
import io
import math
from importlib import resources

import numba
import numpy as np

from ..errors import InputError
from ..spec.schema import check_number

__all__ = [
    "KALKER_TABLE_NU",
    "kalker_coefficients",
    "creep_coefficients",
    "kalker_coefficients_nb",
    "creep_coefficients_nb",
    "load_kalker_table",
]

#: Poisson's ratios of the table columns.
KALKER_TABLE_NU = (0.0, 0.25, 0.5)
_COEFFS = ("C11", "C22", "C23", "C33")


def load_kalker_table() -> np.ndarray:
    """Read the shipped Kalker table.

    Returns
    -------
    numpy.ndarray, shape (2, 10, 3, 4)
        ``table[branch, row, inu, icoef]``: branch 0 is a <= b (g = a/b), branch 1 is a > b
        (g = b/a); row k holds g = (k+1)/10 (row 9 is g = 1, common to both branches); inu indexes
        ν = 0, 0.25, 0.5; icoef indexes C11, C22, C23, C33.
    """
    text = resources.files("raildyn").joinpath("data/tables/kalker_creep_coefficients.csv")
    lines = [ln for ln in text.read_text(encoding="utf-8").splitlines()
             if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.DictReader(io.StringIO("\n".join(lines))))
    table = np.full((2, 10, 3, 4), np.nan)
    suffix = {0.0: "nu0", 0.25: "nu025", 0.5: "nu05"}
    for row in rows:
        branch = 0 if row["branch"].strip() == "a<=b" else 1
        g = float(row["g"])
        k = int(round(10.0 * g)) - 1
        for inu, nu in enumerate(KALKER_TABLE_NU):
            for ic, name in enumerate(_COEFFS):
                key = f"{name}_{suffix[nu]}" + ("_unverified" if name == "C33" else "")
                table[branch, k, inu, ic] = float(row[key])
    table[1, 9] = table[0, 9]  # g = 1 (a = b) is shared by both branches
    if np.isnan(table).any():
        raise RuntimeError("kalker_creep_coefficients.csv is incomplete")
    return table


_TABLE = load_kalker_table()


@numba.njit(cache=True)
def _nu_rule(c0, c1, c2, nu):
    # parabola through 1/C at nu = 0, 0.25, 0.5 (CONTACT linrol)
    cc = ((nu - 0.25) * (nu - 0.5) * 8.0 / c0
          - (nu - 0.5) * nu * 16.0 / c1
          + nu * (nu - 0.25) * 8.0 / c2)
    return 1.0 / cc


@numba.njit(cache=True)
def _table_value(branch, g, nu, icoef):
    t = 10.0 * g
    i0 = int(math.floor(t)) - 1
    if i0 < 0:
        i0 = 0
    if i0 > 8:
        i0 = 8
    fac = t - (i0 + 1.0)
    c0 = (1.0 - fac) * _TABLE[branch, i0, 0, icoef] + fac * _TABLE[branch, i0 + 1, 0, icoef]
    c1 = (1.0 - fac) * _TABLE[branch, i0, 1, icoef] + fac * _TABLE[branch, i0 + 1, 1, icoef]
    c2 = (1.0 - fac) * _TABLE[branch, i0, 2, icoef] + fac * _TABLE[branch, i0 + 1, 2, icoef]
    return _nu_rule(c0, c1, c2, nu)


@numba.njit(cache=True)
def kalker_coefficients_nb(a_over_b, nu):
    """Compiled core of :func:`kalker_coefficients` (no input checks). Returns (C11, C22, C23, C33)."""
    if a_over_b <= 1.0:
        branch = 0
        g = a_over_b
    else:
        branch = 1
        g = 1.0 / a_over_b
    if g >= 0.1:
        c11 = _table_value(branch, g, nu, 0)
        c22 = _table_value(branch, g, nu, 1)
        c23 = _table_value(branch, g, nu, 2)
        c33 = _table_value(branch, g, nu, 3)
        return c11, c22, c23, c33
    # beyond the table: Kalker's asymptote scaled to match the g = 0.1 row (continuous)
    a11, a22, a23 = _asymptotes(branch, g, nu)
    b11, b22, b23 = _asymptotes(branch, 0.1, nu)
    c11 = a11 * _table_value(branch, 0.1, nu, 0) / b11
    c22 = a22 * _table_value(branch, 0.1, nu, 1) / b22
    c23 = a23 * _table_value(branch, 0.1, nu, 2) / b23
    c33_01 = _table_value(branch, 0.1, nu, 3)
    if branch == 0:
        c33 = c33_01 * 0.1 / g
    else:
        c33 = c33_01
    return c11, c22, c23, c33


@numba.njit(cache=True)
def _asymptotes(branch, g, nu):
    """Kalker's g -> 0 asymptotes of C11, C22, C23 (as coded in CONTACT ``linrol``)."""
    pi = math.pi
    if branch == 0:
        c11 = pi * pi / 4.0 / (1.0 - nu)
        c22 = pi * pi / 4.0
        c23 = pi * math.sqrt(g) / 3.0 / (1.0 - nu) * (1.0 + nu * (math.log(16.0 / g) - 5.0))
    else:
        al = math.log(16.0 / (g * g))
        c11 = 2.0 * pi / (al - 2.0 * nu) / g * (1.0 + (3.0 - math.log(4.0)) / (al - 2.0 * nu))
        c22 = (2.0 * pi / g * (1.0 + (1.0 - nu) * (3.0 - math.log(4.0)) / ((1.0 - nu) * al + 2.0 * nu))
               / ((1.0 - nu) * al + 2.0 * nu))
        c23 = 2.0 * pi / 3.0 / g ** 1.5 / ((1.0 - nu) * al - 2.0 + 4.0 * nu)
    return c11, c22, c23


@numba.njit(cache=True)
def creep_coefficients_nb(a, b, shear_modulus, nu, correction):
    """Compiled core of :func:`creep_coefficients` (no input checks). Returns (f11, f22, f23, f33)."""
    c11, c22, c23, c33 = kalker_coefficients_nb(a / b, nu)
    return creep_coefficients_from_nb(c11, c22, c23, c33, a, b, shear_modulus, correction)


@numba.njit(cache=True)
def creep_coefficients_from_nb(c11, c22, c23, c33, a, b, shear_modulus, correction):
    """(f11, f22, f23, f33) from Kalker's C_ij of the ellipse: k G ab C11, k G ab C22,
    k G (ab)^{3/2} C23, k G (ab)² C33 (k the correction factor)."""
    ab = a * b
    k = correction * shear_modulus
    return k * ab * c11, k * ab * c22, k * ab * math.sqrt(ab) * c23, k * ab * ab * c33



def _check_nu(nu):
    v = float(nu)
    if not math.isfinite(v) or v < 0.0 or v > 0.5:
        raise InputError("nu", f"Poisson's ratio must lie in [0, 0.5] (table range), got {nu!r}")
    return v


def kalker_coefficients(a_over_b: float, nu: float) -> tuple[float, float, float, float]:
    """Kalker's linear-theory creepage coefficients for an elliptic contact.

    Parameters
    ----------
    a_over_b : float
        Ratio of the semi-axis in the rolling direction a to the lateral semi-axis b [-], > 0.
    nu : float
        Poisson's ratio [-], 0 <= ν <= 0.5 (combined value of wheel and rail).

    Returns
    -------
    C11, C22, C23, C33 : float
        Dimensionless coefficients (Kalker 1990, Table E.3), interpolated linearly in
        g = min(a/b, b/a) and with a parabola in ν through 1/C (CONTACT ``linrol``); Kalker's
        asymptotes for g < 0.1 (see module docstring; C33 is unverified, see the table README).

    Raises
    ------
    InputError
        If a/b is not positive and finite or ν lies outside [0, 0.5].
    """
    aob = check_number("a_over_b", a_over_b, minimum=0.0, strict=True)
    return tuple(float(c) for c in kalker_coefficients_nb(aob, _check_nu(nu)))


def creep_coefficients(a: float, b: float, shear_modulus: float, nu: float,
                       correction: float = 1.0) -> tuple[float, float, float, float]:
    """Kalker's linear creep coefficients f11, f22, f23, f33 (thesis §3.3.3.1).

    ``f11 = k G a b C11``, ``f22 = k G a b C22``, ``f23 = k G (ab)^{3/2} C23``,
    ``f33 = k G (ab)^2 C33``; the linear law is then X = -f11 ξx, T = -f22 ξy - f23 ξsp,
    M = f23 ξy - f33 ξsp.

    Parameters
    ----------
    a, b : float
        Contact-ellipse semi-axes in the rolling and lateral directions [m].
    shear_modulus : float
        Combined shear modulus G [Pa].
    nu : float
        Poisson's ratio [-].
    correction : float, optional
        Factor k applied to all coefficients [-]; 1.0 (default) is Kalker's theory, 0.7 the usual
        value in vehicle-dynamics simulation (thesis §5.4.3). Must be positive.

    Returns
    -------
    f11 [N], f22 [N], f23 [N·m], f33 [N·m²] : float
    """
    a = check_number("a", a, minimum=0.0, strict=True)
    b = check_number("b", b, minimum=0.0, strict=True)
    g = check_number("shear_modulus", shear_modulus, minimum=0.0, strict=True)
    k = check_number("correction", correction, minimum=0.0, strict=True)
    return tuple(float(f) for f in creep_coefficients_nb(a, b, g, _check_nu(nu), k))
