"""A small declarative schema for TOML descriptions: fields with unit, range and documentation.

A description file is checked against a tree of :class:`Table` and :class:`Field` objects.
Every error names the dotted field path, the value given and what is allowed; unknown keys are
errors (a typo must never silently fall back to a default). The same schema objects produce the
field reference in ``docs/`` so that the documentation cannot drift from the checks.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ..errors import InputError

__all__ = ["Field", "Table", "MapOf", "ListOf", "read_toml", "validate", "apply_overrides",
           "parse_value", "check_number"]


# Plausible ceilings by unit, for every numeric field without a maximum of its own: far above
# any railway vehicle (a 1000 t body, a 1e13 N/m spring; Kalker coefficients ×1e5 for the
# stiff-creep limit) and far below the magnitudes at which the linear algebra of the model
# breaks (1e300 masses or stiffnesses overflow ‖K‖ and make the mass matrix numerically
# singular). A field with a tighter physical range states it itself.
PLAUSIBLE_MAXIMUM = {
    "kg": 1.0e6, "kg*m^2": 1.0e9,
    "N/m": 1.0e13, "N*s/m": 1.0e10, "N*m/rad": 1.0e12, "N*m*s/rad": 1.0e11,
    "N": 1.0e13, "N*m": 1.0e11, "N*m^2": 1.0e10, "Pa": 1.0e13,
    "m": 1.0e6, "m/s": 1.0e3, "m/s^2": 1.0e3, "s": 1.0e6, "Hz": 1.0e4, "1/s": 1.0e6,
}

# Plausible floors of strictly positive masses and inertias (a field "> 0" of these units):
# below them the mass matrix is numerically singular next to the other bodies.
PLAUSIBLE_MINIMUM = {"kg": 1.0e-3, "kg*m^2": 1.0e-4}


@dataclass(frozen=True)
class Field:
    """One scalar (or fixed-type) field.

    Parameters
    ----------
    kind : {"float", "int", "str", "bool", "choice", "floats"}
    unit : str
        SI unit, ``"-"`` for dimensionless, ``""`` for non-numeric.
    doc : str
        One line for the field reference.
    minimum, maximum : float, optional
        Valid range; ``exclusive_minimum`` makes the minimum strict (``> 0``).
    default : object, optional
        ``REQUIRED`` when the field must be given.
    choices : tuple of str, optional
        Allowed values for ``kind="choice"``.
    """

    kind: str
    unit: str = "-"
    doc: str = ""
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    default: Any = "__required__"
    choices: tuple[str, ...] = ()

    @property
    def upper(self) -> float | None:
        """The field's maximum, or the unit's plausible ceiling (:data:`PLAUSIBLE_MAXIMUM`)."""
        if self.maximum is not None:
            return self.maximum
        return PLAUSIBLE_MAXIMUM.get(self.unit) if self.kind in ("float", "floats") else None

    @property
    def lower(self) -> float | None:
        """The field's minimum, raised to the unit's plausible floor for a strictly positive
        mass or inertia (:data:`PLAUSIBLE_MINIMUM`)."""
        if self.exclusive_minimum and self.minimum == 0.0 and self.unit in PLAUSIBLE_MINIMUM:
            return PLAUSIBLE_MINIMUM[self.unit]
        return self.minimum

    @property
    def required(self) -> bool:
        return isinstance(self.default, str) and self.default == "__required__"

    def allowed(self) -> str:
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "int" and self.minimum is not None and self.minimum == self.maximum:
            return f"the integer {self.minimum:g}"
        if self.kind in ("float", "int", "floats"):
            lo = "" if self.minimum is None else (
                f"{'>' if self.exclusive_minimum else '>='} {self.minimum:g}"
                + (f" (at least {self.lower:g})" if self.lower != self.minimum else ""))
            hi = "" if self.upper is None else f"<= {self.upper:g}"
            rng = " and ".join(s for s in (lo, hi) if s)
            what = {"float": "a number", "int": "an integer",
                    "floats": "a list of numbers"}[self.kind]
            unit = f" [{self.unit}]" if self.unit not in ("", "-") else ""
            return f"{what}{unit}" + (f" {rng}" if rng else "")
        return {"str": "a string", "bool": "true or false"}.get(self.kind, self.kind)

    def check(self, value: Any, path: str) -> Any:
        if self.kind == "float":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(path, f"got {value!r}; expected {self.allowed()}")
            value = float(value)
            self._check_range(value, path)
            return value
        if self.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(path, f"got {value!r}; expected {self.allowed()}")
            self._check_range(value, path)
            return value
        if self.kind == "floats":
            if not isinstance(value, (list, tuple)) or not value:
                raise InputError(path, f"got {value!r}; expected {self.allowed()}")
            out = []
            for i, v in enumerate(value):
                if isinstance(v, bool) or not isinstance(v, (int, float)):
                    raise InputError(f"{path}[{i}]", f"got {v!r}; expected a number")
                self._check_range(float(v), f"{path}[{i}]")
                out.append(float(v))
            return tuple(out)
        if self.kind == "str":
            if not isinstance(value, str) or not value:
                raise InputError(path, f"got {value!r}; expected a non-empty string")
            return value
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise InputError(path, f"got {value!r}; expected true or false")
            return value
        if self.kind == "choice":
            if value not in self.choices:
                raise InputError(path, f"got {value!r}; expected {self.allowed()}")
            return value
        raise InputError(path, f"unsupported field kind {self.kind!r}")  # schema bug

    def _check_range(self, value: float, path: str) -> None:
        if not math.isfinite(value):
            raise InputError(path, f"got {value!r}; expected a finite number")
        lo = self.lower
        if lo is not None and (value < lo or (self.exclusive_minimum and lo == self.minimum
                                              and value == lo)):
            raise InputError(path, f"got {value!r}; expected {self.allowed()}")
        if self.upper is not None and value > self.upper:
            raise InputError(path, f"got {value!r}; expected {self.allowed()}")


@dataclass(frozen=True)
class Table:
    """A TOML table with known keys. ``required=False`` makes the whole table optional."""

    fields: Mapping[str, Any]
    doc: str = ""
    required: bool = True


@dataclass(frozen=True)
class MapOf:
    """A table of user-named entries, each following ``item`` (e.g. ``[cars.<name>]``)."""

    item: Any
    doc: str = ""
    required: bool = True
    min_items: int = 1


@dataclass(frozen=True)
class ListOf:
    """An array (of tables or values) whose items follow ``item``."""

    item: Any
    doc: str = ""
    required: bool = True
    min_items: int = 1


def check_number(name: str, value: Any, unit: str = "-", minimum: float | None = None,
                 maximum: float | None = None, strict: bool = False) -> float:
    """A finite float argument of an API function, in range, or an :class:`InputError`.

    ``strict`` makes the minimum exclusive (``> minimum``).
    """
    if not isinstance(value, bool):
        try:
            value = float(value)
        except (TypeError, ValueError):
            pass
    return Field("float", unit, minimum=minimum, maximum=maximum,
                 exclusive_minimum=strict).check(value, name)


def validate(data: Any, schema: Any, path: str = "") -> Any:
    """Check ``data`` against ``schema``; return plain dicts/lists with defaults filled in."""
    if isinstance(schema, Field):
        return schema.check(data, path)
    if isinstance(schema, Table):
        if not isinstance(data, dict):
            raise InputError(path or "<file>", f"got {data!r}; expected a table")
        unknown = sorted(set(data) - set(schema.fields))
        if unknown:
            known = ", ".join(sorted(schema.fields))
            raise InputError(_join(path, unknown[0]),
                             f"unknown key; allowed keys here are: {known}")
        out = {}
        for key, sub in schema.fields.items():
            sub_path = _join(path, key)
            if key in data:
                out[key] = validate(data[key], sub, sub_path)
            elif isinstance(sub, Field):
                if sub.required:
                    raise InputError(sub_path, f"missing; expected {sub.allowed()}"
                                     + (f" ({sub.doc})" if sub.doc else ""))
                out[key] = sub.default
            elif getattr(sub, "required", True):
                what = "list" if isinstance(sub, ListOf) else "table"
                raise InputError(sub_path, f"missing {what}" + (f" ({sub.doc})" if sub.doc
                                                                 else ""))
            else:
                out[key] = None
        return out
    if isinstance(schema, MapOf):
        if not isinstance(data, dict):
            raise InputError(path, f"got {data!r}; expected a table of named entries")
        if len(data) < schema.min_items:
            raise InputError(path, f"needs at least {schema.min_items} entr"
                             f"{'y' if schema.min_items == 1 else 'ies'}")
        return {k: validate(v, schema.item, _join(path, k)) for k, v in data.items()}
    if isinstance(schema, ListOf):
        if not isinstance(data, list):
            raise InputError(path, f"got {data!r}; expected a list")
        if len(data) < schema.min_items:
            raise InputError(path, f"has {len(data)} item(s); needs at least {schema.min_items}")
        return [validate(v, schema.item, f"{path}[{i}]") for i, v in enumerate(data)]
    raise TypeError(f"bad schema node at {path}: {schema!r}")


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def read_toml(path: str | Path) -> dict:
    """Read a TOML file; a missing file or a syntax error becomes an :class:`InputError`."""
    p = Path(path)
    if p.is_dir():
        raise InputError("", f"{p} is a folder; expected a TOML file")
    if not p.is_file():
        raise InputError("", f"file not found: {p}")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError("", f"cannot read: {exc.strerror or exc}", source=str(p)) from None
    if raw.startswith(b"\xef\xbb\xbf"):
        raise InputError("", "starts with a UTF-8 byte-order mark (BOM), which TOML does not "
                         "allow; save the file as UTF-8 without BOM", source=str(p))
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError("", f"not valid TOML: {exc}", source=str(p)) from None
    except UnicodeDecodeError:
        raise InputError("", "not a text (UTF-8) TOML file", source=str(p)) from None
    except RecursionError:
        raise InputError("", "arrays or tables nested too deeply (a description needs at "
                         "most a few levels)", source=str(p)) from None


def parse_value(text: str) -> Any:
    """Parse the value of a ``--set path=value`` override with TOML's rules (``15000``, ``1e5``,
    ``true``, ``"name"``, ``[1, 2]``); a bare word is taken as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:
        raise InputError("--set", f"value {text[:40]!r}... nested too deeply") from None


def apply_overrides(data: dict, overrides: Mapping[str, Any] | None) -> dict:
    """Return a copy of raw TOML ``data`` with dotted-path ``overrides`` applied.

    Each path must name an existing table, except that an optional top-level table left out of
    the file (``front_end.condition``) is created; the last key may be new only where the schema
    allows it — validation that follows checks both. Strings are parsed with
    :func:`parse_value`.
    """
    import copy

    out = copy.deepcopy(data)
    for dotted, value in (overrides or {}).items():
        if isinstance(value, str):
            value = parse_value(value)
        keys = dotted.split(".")
        node = out
        for i, key in enumerate(keys[:-1]):
            if i == 0 and key not in node and len(keys) == 2:
                # an optional top-level table the file leaves out (e.g. front_end, model):
                # create it; validation rejects it if the schema has no such table
                node[key] = {}
            if not isinstance(node, dict) or key not in node:
                raise InputError(dotted, f"cannot override: {'.'.join(keys[:i + 1])!r} "
                                 "is not in the description")
            node = node[key]
        if not isinstance(node, dict):
            raise InputError(dotted, "cannot override: parent is not a table")
        node[keys[-1]] = value
    return out


def field_reference(schema: Any, path: str = "") -> list[tuple[str, str, str, str]]:
    """Rows (path, unit, allowed, doc) describing every field of ``schema`` (for the docs)."""
    rows: list[tuple[str, str, str, str]] = []
    if isinstance(schema, Field):
        dflt = "" if schema.required else f" (default {schema.default!r})"
        rows.append((path, schema.unit, schema.allowed() + dflt, schema.doc))
    elif isinstance(schema, Table):
        for k, sub in schema.fields.items():
            rows += field_reference(sub, _join(path, k))
    elif isinstance(schema, MapOf):
        rows += field_reference(schema.item, _join(path, "<name>"))
    elif isinstance(schema, ListOf):
        rows += field_reference(schema.item, f"{path}[i]")
    return rows

