"""Element kinds: each registers its parameters (field, unit, range), how its local coordinates
follow from its markers, its linearised matrices and its compiled law.

One registry serves every vehicle kind: a builder (:mod:`raildyn.model.builders`) writes a
:class:`~raildyn.model.topology.Connection` naming a kind and its parameters, and
:func:`build_elements` turns it into :class:`~raildyn.model.elements.Element` objects (the
kinematic maps J, E from the markers through the constraint elimination, and the local
matrices). The nonlinear kernel (:mod:`raildyn.simulation.topology_kernel`) reads the same
table: each kind names its compiled law (``law``, one of :data:`LAWS`, dispatched by
:func:`raildyn.model.kind_laws.element_law`) and fills that law's parameter vector
(``ElementKind.parameters``).

Each module of this package holds one kind or one family of kinds with the laws that are new
with them (:mod:`.base` says what they register); the package imports every module it holds,
in the order of their names, so **adding a kind, with or without a new compiled law, is one
module here** (``docs/architecture.md``): the kernel's dispatcher is built from the
registered laws.

Local coordinates and signs: a connection's deflection is marker a minus marker b
(``d = r_a − r_b``), its force on body a is ``−f(d, ḋ)`` and on body b ``+f``.
"""

from __future__ import annotations

import importlib
import pkgutil

from .base import (
    KINDS,
    LAWS,
    BuildContext,
    ElementKind,
    Law,
    build_elements,
    check_params,
    law,
    register,
)

__all__ = [
    "KINDS",
    "LAWS",
    "MODULES",
    "BuildContext",
    "ElementKind",
    "Law",
    "build_elements",
    "check_params",
    "law",
    "register",
]

MODULES: tuple[str, ...] = tuple(sorted(
    m.name for m in pkgutil.iter_modules(__path__) if m.name != "base"))
"""The kind modules of this package, imported in this order (their laws' kernel numbers
follow it)."""

for _name in MODULES:
    importlib.import_module(f"{__name__}.{_name}")
del _name
