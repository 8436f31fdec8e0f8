"""Every analysis a study can run, by name: the linear ones (:mod:`raildyn.studies.analyses`,
which also holds the registry) and the nonlinear ones (:mod:`raildyn.studies.nonlinear`), each
registered when its module is imported — here."""

from __future__ import annotations

from ..errors import InputError
from . import nonlinear  # noqa: F401  (registers the nonlinear analyses)
from .analyses import ANALYSES, Analysis

__all__ = ["get_analysis"]


def get_analysis(name: str, path: str = "analysis") -> Analysis:
    """The registered analysis ``name``; an unknown name is an error at ``path`` that lists
    the available ones."""
    if name not in ANALYSES:
        raise InputError(path, f"got {name!r}; available analyses: {', '.join(sorted(ANALYSES))}")
    return ANALYSES[name]
