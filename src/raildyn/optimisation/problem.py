"""An optimisation problem: design variables by dotted path with bounds, an objective,
constraints, robust cases and optimiser settings — read from a TOML problem file and checked
against the train it applies to (docs/optimisation.md lists every key).

The optimiser works on normalised variables u ∈ [0, 1]: u = (p − lower)/(upper − lower)
(``scale = "linear"``) or u = ln(p/lower)/ln(upper/lower) (``scale = "log"``, for parameters
that range over decades, such as stiffnesses and dampings).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import scipy.optimize

from ..contact.linear import joly_equivalent_conicity
from ..errors import InputError
from ..linear.sensitivity import _get
from ..spec.schema import Field, Table, apply_overrides, read_toml, validate
from .quantities import Change, parse_quantity

__all__ = ["Variable", "Problem", "load_problem", "parse_problem", "flatten"]

OPTIMISER = Table({
    "method": Field("choice", "", "scipy.optimize method", choices=("SLSQP", "trust-constr"),
                    default="SLSQP"),
    "max_iterations": Field("int", "-", "iterations of each local run", minimum=1,
                            maximum=10000, default=100),
    "tolerance": Field("float", "-", "convergence tolerance on the objective (SLSQP ftol, "
                       "trust-constr gtol)", minimum=0.0, exclusive_minimum=True, default=1e-8),
    "feasibility_tolerance": Field("float", "-", "largest constraint violation accepted as "
                                   "feasible", minimum=0.0, default=1e-6),
    "starts": Field("int", "-", "local runs: the nominal design, then starts − 1 points of a "
                    "Latin hypercube of the bounds", minimum=1, maximum=1000, default=1),
    "seed": Field("int", "-", "seed of the Latin hypercube", minimum=0, default=0),
}, required=False)

VARIABLE = Table({
    "path": Field("str", "", "dotted path of a numeric field of the train file"),
    "lower": Field("float", "SI", "lower bound"),
    "upper": Field("float", "SI", "upper bound"),
    "scale": Field("choice", "", "how the optimiser sees the variable",
                   choices=("linear", "log"), default="linear"),
    "weight": Field("float", "-", "weight in the change from nominal", minimum=0.0,
                    default=1.0),
})


@dataclass(frozen=True)
class Variable:
    """A design variable: a numeric field of the train file between bounds."""

    path: str
    lower: float
    upper: float
    scale: str
    weight: float
    nominal: float

    def to_unit(self, p):
        p = np.asarray(p, float)
        if self.scale == "log":
            return np.log(p / self.lower) / np.log(self.upper / self.lower)
        return (p - self.lower) / (self.upper - self.lower)

    def from_unit(self, u):
        u = np.asarray(u, float)
        if self.scale == "log":
            return self.lower * (self.upper / self.lower) ** u
        return self.lower + u * (self.upper - self.lower)

    def dp_du(self, u):
        if self.scale == "log":
            return self.from_unit(u) * np.log(self.upper / self.lower)
        return np.full_like(np.asarray(u, float), self.upper - self.lower)


@dataclass
class Problem:
    """A checked optimisation problem (see the module docstring)."""

    variables: tuple[Variable, ...]
    objective: Any
    constraints: tuple[Any, ...]
    fixed: Mapping[str, Any]
    cases: tuple[tuple[str, Mapping[str, Any]], ...]
    method: str = "SLSQP"
    max_iterations: int = 100
    tolerance: float = 1e-8
    feasibility_tolerance: float = 1e-6
    starts: int = 1
    seed: int = 0
    source: str | None = None
    train_file: str | None = None
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(v.path for v in self.variables)


def flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}, "c.d": 2}`` → ``{"a.b": 1, "c.d": 2}`` (dotted override paths)."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            out.update(flatten(v, key))
        else:
            out[key] = v
    return out


PROBLEM_KEYS = ("train", "fixed", "variables", "objective", "constraints", "robust",
                "optimiser")


def load_problem(path, train=None):
    """Read a problem file; returns ``(train, problem)``.

    The train is ``train`` if given, else the file named by the problem's ``train`` key
    (relative to the problem file).
    """
    from ..spec.vehicles import load
    raw = read_toml(path)
    if train is None:
        name = raw.get("train")
        if not isinstance(name, str) or not name:
            raise InputError("train", f"got {name!r}; expected the train file (relative to "
                             "the problem file)", source=str(path))
        train = load(Path(path).parent / name)
    try:
        return train, parse_problem(raw, train, source=str(path))
    except InputError as exc:
        if exc.source is None:
            raise InputError(exc.path, exc.message, source=str(path)) from None
        raise


def _robust_case(c: Any, path: str, base: Mapping[str, Any], fixed: Mapping[str, Any]):
    """(name, overrides) of a ``[[robust]]`` table. ``conicity = γe`` sets ``contact.gamma0``
    to the contact angle giving that equivalent conicity with the case's other contact data
    (Joly, eq. 3.6; ``raildyn.contact.linear.joly_equivalent_conicity``), solved by Brent's
    method within the schema's range of γ0."""
    if not isinstance(c, dict) or set(c) - {"name", "overrides", "conicity"}:
        raise InputError(path, "expected name = '...' and overrides = {PATH = value, ...} "
                         "and/or conicity = γe")
    name = Field("str", "").check(c.get("name"), f"{path}.name")
    ov = c.get("overrides", {})
    if not isinstance(ov, dict) or not (ov or "conicity" in c):
        raise InputError(f"{path}.overrides", f"got {ov!r}; expected a table of PATH = value")
    ov = flatten(ov)
    if "conicity" in c:
        target = Field("float", "-", minimum=0.0, exclusive_minimum=True).check(
            c["conicity"], f"{path}.conicity")
        if "contact.gamma0" in ov:
            raise InputError(f"{path}.conicity", "give conicity or contact.gamma0, not both")
        contact = apply_overrides(dict(base), {**fixed, **ov}).get("contact", {})
        try:
            args = tuple(float(contact[k]) for k in ("e0", "r0", "rho_wheel", "rho_rail"))
        except (KeyError, TypeError, ValueError):
            raise InputError(f"{path}.conicity", "needs the [contact] table's e0, r0, "
                             "rho_wheel and rho_rail") from None
        f = lambda g: joly_equivalent_conicity(g, *args) - target
        lo, hi = 1e-6, min(0.8, 0.999 * args[0] / args[1])
        if not (f(lo) < 0 < f(hi)):
            raise InputError(f"{path}.conicity", f"got {target!r}; Joly's conicity of this "
                             f"contact spans {f(lo) + target:.3g}..{f(hi) + target:.3g} "
                             "for contact angles in the allowed range")
        ov["contact.gamma0"] = float(scipy.optimize.brentq(f, lo, hi, xtol=1e-14))
    return name, ov


def parse_problem(raw: Mapping[str, Any], train, source: str | None = None) -> Problem:
    """Check a problem (the TOML data as a dict) against ``train`` (a Train or Rig)."""
    from ..spec.vehicles import parse
    unknown = sorted(set(raw) - set(PROBLEM_KEYS))
    if unknown:
        raise InputError(unknown[0], "unknown key; allowed keys are: " + ", ".join(PROBLEM_KEYS))
    fixed = raw.get("fixed", {}) or {}
    if not isinstance(fixed, dict):
        raise InputError("fixed", f"got {fixed!r}; expected a table of PATH = value")
    fixed = flatten(fixed)
    base = getattr(train, "raw", None)
    if not base:
        raise InputError("train", "the train has no raw data (load it with raildyn.load)")
    src = getattr(train, "source", None)
    cases = [("nominal", {})]
    robust = raw.get("robust")
    if robust is not None:
        if not isinstance(robust, list) or not robust:
            raise InputError("robust", "expected one or more [[robust]] tables, each with a "
                             "name and overrides = {PATH = value, ...} and/or conicity = γe")
        cases = [_robust_case(c, f"robust[{i}]", base, fixed) for i, c in enumerate(robust)]
    case_raw = []
    for name, ov in cases:
        try:
            parse(base, {**fixed, **ov}, source=src)
        except InputError as exc:
            where = "fixed" if exc.path in fixed else f"robust '{name}'"
            raise InputError(f"{where}: {exc.path}", exc.message) from None
        case_raw.append(apply_overrides(dict(base), {**fixed, **ov}))

    items = raw.get("variables")
    if not isinstance(items, list) or not items:
        raise InputError("variables", "expected one or more [[variables]] tables with path, "
                         "lower, upper")
    variables = []
    for i, item in enumerate(items):
        path = f"variables[{i}]"
        d = validate(item, VARIABLE, path)
        lo, hi = d["lower"], d["upper"]
        if not lo < hi:
            raise InputError(f"{path}.upper", f"got lower = {lo!r}, upper = {hi!r}; needs "
                             "lower < upper")
        if d["scale"] == "log" and lo <= 0:
            raise InputError(f"{path}.lower", f"got {lo!r}; a log-scale variable needs "
                             "lower > 0")
        try:
            nominal = _get(case_raw[0], d["path"])
        except InputError as exc:
            raise InputError(f"{path}.path", f"{d['path']!r}: {exc.message}") from None
        for cr in case_raw[1:]:
            _get(cr, d["path"])
        if d["path"] in {v.path for v in variables}:
            raise InputError(f"{path}.path", f"{d['path']!r} is already a variable")
        if any(d["path"] in ov for _, ov in cases) or d["path"] in fixed:
            raise InputError(f"{path}.path", f"{d['path']!r} is also set by [fixed] or a "
                             "robust case")
        for bound in ("lower", "upper"):      # the train must accept both bounds
            try:
                parse(base, {**fixed, **cases[0][1], d["path"]: d[bound]}, source=src)
            except InputError as exc:
                raise InputError(f"{path}.{bound}", f"{d[bound]!r} is not valid for "
                                 f"{d['path']!r}: {exc.message}") from None
        if not math.isfinite(nominal):
            raise InputError(f"{path}.path", f"nominal value {nominal!r} is not finite")
        variables.append(Variable(d["path"], lo, hi, d["scale"], d["weight"], nominal))

    obj = raw.get("objective")
    if obj is None:
        raise InputError("objective", "missing table [objective] with a kind")
    objective = parse_quantity(obj, "objective", "objective")
    constraints = []
    cons = raw.get("constraints", [])
    if not isinstance(cons, list):
        raise InputError("constraints", "expected [[constraints]] tables")
    for i, c in enumerate(cons):
        constraints.append(parse_quantity(c, f"constraints[{i}]", "constraint"))
    names = [q.name for q in constraints]
    for i, n in enumerate(names):
        if names.index(n) != i:
            raise InputError(f"constraints[{i}].name", f"{n!r} is used twice; give a name")
    for i, q in enumerate([objective] + constraints):
        if isinstance(q, Change):
            q.check_variables(variables, "objective" if i == 0 else f"constraints[{i - 1}]")
    opt = validate(raw.get("optimiser", {}) or {}, OPTIMISER, "optimiser")
    return Problem(variables=tuple(variables), objective=objective,
                   constraints=tuple(constraints), fixed=fixed, cases=tuple(cases),
                   method=opt["method"], max_iterations=opt["max_iterations"],
                   tolerance=opt["tolerance"],
                   feasibility_tolerance=opt["feasibility_tolerance"], starts=opt["starts"],
                   seed=opt["seed"], source=source, train_file=raw.get("train"),
                   raw=dict(raw))
