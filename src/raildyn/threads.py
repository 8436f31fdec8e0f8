"""One BLAS thread for the small dense linear algebra of a model (a process-wide helper).

On a two-core machine a multi-threaded BLAS spends more time starting and synchronising
threads than computing on the 100–200-state matrices of a train model: the eigenvalue
condition numbers of the 13-car set take 7.9 ms threaded against 1.2 ms on one thread, and
SuperLU's many-column solves of a 400-car elimination 5 s against 0.25 s. Creating a
``threadpoolctl`` controller scans the loaded libraries (~10 ms), so one is made per process.
"""

from __future__ import annotations

from functools import lru_cache, wraps

from threadpoolctl import ThreadpoolController

__all__ = ["on_single_blas_thread", "single_blas_thread"]


@lru_cache(maxsize=1)
def _controller() -> ThreadpoolController:
    return ThreadpoolController()


def single_blas_thread():
    """Context manager: BLAS limited to one thread inside it."""
    return _controller().limit(limits=1, user_api="blas")


def on_single_blas_thread(fn):
    """Decorator: ``fn`` runs with BLAS limited to one thread (:func:`single_blas_thread`
    entered at each call)."""
    @wraps(fn)
    def wrapper(*args, **kwargs):
        with single_blas_thread():
            return fn(*args, **kwargs)
    return wrapper
