"""The element registry: what an element kind and a compiled law are, and how they register.

An element kind (:class:`ElementKind`) is its parameters (``spec.schema.Field``: unit, range),
its ``build`` (local coordinates from the markers and the linearised local matrices of the
linear model), the name of its compiled law and how its parameters fill that law's parameter
vector. A compiled law (:class:`Law`) is one numba function with the signature of
:func:`raildyn.model.kind_laws.element_law`, its number of internal states per element and
its parameter layout. Each module of :mod:`raildyn.model.kinds` registers its kinds (and the
laws that are new with them) with :func:`register` and :func:`law`; the package imports every
module it holds, and :mod:`raildyn.model.kind_laws` builds the kernel's dispatcher over the
registered laws, so that adding a kind, with or without a new law, is one module
(``docs/architecture.md``).

Local coordinates and signs: a connection's deflection is marker a minus marker b
(``d = r_a − r_b``), its force on body a is ``−f(d, ḋ)`` and on body b ``+f``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ..elements import Element
from ..topology import FRAME, TRACK, Connection, Reduction

__all__ = [
    "AXES",
    "KINDS",
    "LAWS",
    "NONNEGATIVE",
    "POSITIVE",
    "ROTATIONS",
    "BuildContext",
    "ElementKind",
    "Law",
    "build_elements",
    "check_params",
    "diagonal_parameters",
    "element",
    "law",
    "register",
    "relative",
    "relative_rotation",
]

POSITIVE = dict(minimum=0.0, exclusive_minimum=True)
"""Field options of a strictly positive parameter."""
NONNEGATIVE = dict(minimum=0.0, default=0.0)
"""Field options of a parameter ≥ 0, default 0."""


@dataclass(frozen=True)
class BuildContext:
    """What an element kind may need beyond its markers: the constraint elimination, the
    linear contact (``spec.train.LinearContact``) and its Joly geometry, the static load on
    each station's wheels [N], whether each station's wheels are on a solid axle."""

    reduction: Reduction
    contact: object = None
    geometry: object = None
    loads: np.ndarray | None = None
    solid: tuple[bool, ...] = ()


@dataclass(frozen=True)
class ElementKind:
    """An element kind.

    Attributes
    ----------
    name : str
        The ``kind`` written in a connection.
    doc : str
        One line: what it is, its law, its source.
    fields : dict of str to Field
        Its parameters with unit and range (validated by :func:`check_params`).
    build : callable (Connection, BuildContext) -> list of Element
        Its local coordinates from the markers and its linearised matrices.
    law : str
        Name of its compiled force law in the nonlinear kernel (a :class:`Law` of
        :data:`LAWS`, or ``"wheel_rail_contact"``: the kernel's own contact code).
    parameters : callable (Element, dict) -> ndarray or None
        The flat parameter vector of one of its elements for its law, from the element and
        the connection's validated parameters (in the law's ``parameters`` layout); None for
        the contact.
    kernel_build : callable (Connection, BuildContext) -> list of Element, or None
        The elements the nonlinear kernel takes (their rows L), when they are not ``build``'s:
        a kind with no force about rest has no linear element but still acts (a bump stop
        with a clearance). None: ``build``.
    """

    name: str
    doc: str
    fields: dict
    build: Callable
    law: str
    parameters: Callable | None = None
    kernel_build: Callable | None = None

    @property
    def kernel_elements(self) -> Callable:
        """``kernel_build`` or ``build``."""
        return self.kernel_build or self.build


@dataclass(frozen=True)
class Law:
    """A compiled force law of the topology kernel.

    Attributes
    ----------
    name : str
        The name kinds give as their ``law``.
    function : numba dispatcher
        ``function(d, dd, m, par, p0, s, s0, f, sdot)``: writes the local forces ``f[:m]``
        from the local deflections ``d[:m]`` and rates ``dd[:m]``, the element's parameters
        ``par[p0:]`` and internal states ``s[s0:]``, and the internal-state rates
        ``sdot[s0:]`` (:func:`raildyn.model.kind_laws.element_law`). Allocation-free.
    states : int
        Internal states per element.
    parameters : str
        The layout of the parameter vector, with units.
    doc : str
        The law: equation and source.
    energy : callable (d, par, p0, s, s0) -> float, or None
        Elastic energy [J] stored at local deflections d (Python; for the kernel's
        energy-conservation check, ``TopologySystem.mechanical_energy``).
    """

    name: str
    function: Callable
    states: int
    parameters: str
    doc: str
    energy: Callable | None = None


KINDS: dict[str, ElementKind] = {}
LAWS: dict[str, Law] = {}
"""The registered compiled laws, in registration order (their kernel numbers)."""


def register(name: str, doc: str, fields: dict, law: str, parameters: Callable | None = None,
             kernel_build: Callable | None = None):
    """Decorator: register ``build`` as element kind ``name``.

    ``parameters(element, params)`` fills its law's parameter vector; default
    :func:`diagonal_parameters` (the ``linear`` law's layout). ``kernel_build``: see
    :class:`ElementKind`."""
    if name in KINDS:
        raise ValueError(f"element kind {name!r} registered twice")

    def wrap(build):
        KINDS[name] = ElementKind(name, doc, fields, build, law,
                                  None if law == "wheel_rail_contact"
                                  else parameters or diagonal_parameters, kernel_build)
        return build
    return wrap


def law(name: str, states: int, parameters: str, doc: str, energy: Callable | None = None):
    """Decorator: register a compiled (numba) function as the force law ``name``
    (:class:`Law`); its kernel number is its rank in :data:`LAWS`."""
    if name in LAWS:
        raise ValueError(f"compiled law {name!r} registered twice")

    def wrap(function):
        LAWS[name] = Law(name, function, int(states), parameters, doc, energy)
        return function
    return wrap


def diagonal_parameters(element, params: dict) -> np.ndarray:
    """k_1, c_1, k_2, c_2, … of an element with diagonal local stiffness and damping (the
    ``linear`` law's parameter vector)."""
    m = len(element.local)
    K = element.stiffness if element.stiffness is not None else np.zeros((m, m))
    C = element.damping if element.damping is not None else np.zeros((m, m))
    if np.any(K - np.diag(np.diag(K))) or np.any(C - np.diag(np.diag(C))):
        raise ValueError(f"element {element.name!r}: the compiled law 'linear' takes "
                         "diagonal local matrices")
    return np.ravel(np.column_stack([np.diag(K), np.diag(C)]))


def check_params(kind: str, params: dict, path: str) -> dict:
    """Validate a connection's parameters against its kind's fields (unknown keys are errors)."""
    if kind not in KINDS:
        raise InputError(f"{path}.kind", f"got {kind!r}; expected one of "
                         f"{', '.join(sorted(KINDS))}")
    fields = KINDS[kind].fields
    unknown = sorted(set(params) - set(fields))
    if unknown:
        raise InputError(f"{path}.{unknown[0]}", f"unknown parameter of a {kind!r} element; "
                         f"it takes {', '.join(fields)}")
    out = {}
    for key, f in fields.items():
        if key in params:
            out[key] = f.check(params[key], f"{path}.{key}")
        elif f.required:
            raise InputError(f"{path}.{key}", f"missing; {f.doc} [{f.unit}]")
        else:
            out[key] = f.default
    return out


def build_elements(connections, ctx: BuildContext) -> list[Element]:
    """The elements of every connection, in order."""
    out: list[Element] = []
    for c in connections:
        out.extend(KINDS[c.kind].build(c, ctx))
    return out


# --- kinematics shared by the kinds -------------------------------------------------------

def relative(c: Connection, red: Reduction) -> tuple[np.ndarray, np.ndarray]:
    """Deflection r_a − r_b of a connection's markers over q and r, (3, n) and (3, n_r).

    A track anchor (``body_b = "track"``) is the track centre line under ``c.station``: it
    moves laterally with the alignment and vertically with the level."""
    Ja, Ea = red.marker_rows(c.body_a, c.marker_a)
    if c.body_b == TRACK:
        Jb, Eb = np.zeros_like(Ja), np.zeros_like(Ea)
        Eb[1, 3 * c.station] = 1.0
        Eb[2, 3 * c.station + 1] = 1.0
    elif c.body_b == FRAME:     # a fixed point
        Jb, Eb = np.zeros_like(Ja), np.zeros_like(Ea)
    else:
        Jb, Eb = red.marker_rows(c.body_b, c.marker_b)
    return Ja - Jb, Ea - Eb


def relative_rotation(c: Connection, red: Reduction) -> tuple[np.ndarray, np.ndarray]:
    """Rotation of body a minus body b (φ, χ, ψ), (3, n) and (3, n_r)."""
    Ja, Ea = red.rotation_rows(c.body_a, c.marker_a)
    if c.body_b in (TRACK, FRAME):
        return Ja, Ea
    Jb, Eb = red.rotation_rows(c.body_b, c.marker_b)
    return Ja - Jb, Ea - Eb


def element(c: Connection, J, E, local, units, stiffness, damping, index=None, kind=None,
             **extra) -> Element:
    """An :class:`~raildyn.model.elements.Element` of connection ``c`` (its input map E
    kept only when it is not zero)."""
    has_input = E is not None and bool((np.asarray(E) != 0.0).any())
    return Element(name=c.name, kind=kind or c.kind, J=np.array(J), local=tuple(local),
                   local_units=tuple(units), stiffness=stiffness, damping=damping,
                   index=c.station if index is None else index,
                   E=np.array(E) if has_input else None, **extra)


AXES = ("x", "y", "z")
ROTATIONS = ("roll", "pitch", "yaw")


