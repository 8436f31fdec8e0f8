"""A train's composition: the list of car types, rear to front, and the size limit.

Shared by the articulated set's description (:mod:`raildyn.spec.train`) and the simplified
lateral model's (:mod:`raildyn.lateral.spec`).
"""

from __future__ import annotations

from typing import Any, Mapping

from ..errors import InputError

__all__ = ["MAX_CARS", "check_train_size", "expand_composition"]

# Largest train: 1000 cars are 4003 coordinates (six dense 4003² matrices, 0.8 GB); more
# cannot be modelled on a workstation in reasonable time or memory (:func:`check_train_size`).
MAX_CARS = 1000


def expand_composition(items: list[str], cars: Mapping[str, Any]) -> list[str]:
    """``["end", "intermediate*11", "end"]`` → the car type of each car, rear to front."""
    counts: list[tuple[str, int]] = []
    for i, item in enumerate(items):
        name, star, count = item.partition("*")
        name = name.strip()
        n = 1
        if star:
            try:
                n = int(count.strip()) if count.strip().isdigit() else 0
            except ValueError:
                n = 0
            if n < 1:
                raise InputError(f"composition[{i}]", f"got {item!r}; a repeat is written "
                                 "'name*count' with count a whole number >= 1"
                                 + (" (the count is missing)" if not count.strip() else ""))
        if name not in cars:
            raise InputError(f"composition[{i}]", f"car type {name!r} is not defined; "
                             f"defined car types: {', '.join(sorted(cars))}")
        counts.append((name, n))
    check_train_size(sum(n for _, n in counts))
    return [name for name, n in counts for _ in range(n)]


def check_train_size(n_cars: int, path: str = "composition") -> None:
    """Refuse up front a train too large to build and solve, with the estimate.

    The linear model of N cars has 4 (N + 1) − 1 coordinates and twice as many states; its
    dense matrices take 8 ndof² bytes each, the dense eigen-analysis ~16 n_states² bytes for
    the eigenvectors and about 25 n_states³ floating-point operations.
    """
    if n_cars <= MAX_CARS:
        return
    ndof = 4 * (n_cars + 1) - 1
    states = 2 * ndof
    matrices_gb = 6 * 8.0 * ndof ** 2 / 1e9
    eig_gb = 3 * 16.0 * states ** 2 / 1e9
    raise InputError(path, f"gives {n_cars} cars: {ndof} coordinates, {states} states, about "
                     f"{matrices_gb:.3g} GB for the model's matrices and {eig_gb:.3g} GB and "
                     f"~{25.0 * states ** 3:.2g} floating-point operations for a dense "
                     f"eigen-analysis; at most {MAX_CARS} cars")
