"""Where the cases of a study run: in this process, in a local process pool, or on a Dask
cluster. Every executor calls the same function on chunks of cases (a study's
:func:`raildyn.studies.run.run_cases`), so the results do not depend on where they ran.

BLAS threads: a worker that solves many small eigen problems is fastest single-threaded, and
two workers each starting a multi-threaded BLAS fight for the cores. ``threadpoolctl`` is not a
dependency, so the local pool's workers are *spawned* (fresh interpreters) with
``OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = MKL_NUM_THREADS = 1`` in their environment before
they import numpy (:func:`blas_threads` reports what a process really got). Workers of a Dask
cluster are the cluster's own: start them with those variables set (``dask worker`` inherits the
shell's environment).
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
from contextlib import contextmanager
from typing import Any, Callable, Iterable, Iterator, Sequence

from ..errors import InputError

__all__ = ["SerialExecutor", "ProcessExecutor", "DaskExecutor", "blas_threads",
           "make_executor", "BLAS_ENV"]

BLAS_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def blas_threads() -> int | None:
    """Threads the OpenBLAS loaded by numpy in this process will use, or None if unknown.

    Read from the library itself (``openblas_get_num_threads``, whatever its symbol prefix),
    found through ``/proc/self/maps``; needs no extra package.
    """
    import numpy  # noqa: F401  (loads BLAS)
    try:
        with open("/proc/self/maps") as fh:
            libs = {line.split()[-1] for line in fh if "openblas" in line.lower()}
    except OSError:
        return None
    for lib in sorted(libs):
        try:
            handle = ctypes.CDLL(lib)
        except OSError:
            continue
        for sym in ("scipy_openblas_get_num_threads64_", "openblas_get_num_threads64_",
                    "openblas_get_num_threads"):
            fn = getattr(handle, sym, None)
            if fn is not None:
                fn.restype = ctypes.c_int
                return int(fn())
    return None


def _worker_probe(_=None) -> dict:
    return {"pid": os.getpid(), "blas_threads": blas_threads(),
            **{k: os.environ.get(k) for k in BLAS_ENV}}


class SerialExecutor:
    """Run the chunks one after the other in this process."""

    name = "serial"
    workers = 1

    def map_unordered(self, fn: Callable, tasks: Sequence) -> Iterator:
        for t in tasks:
            yield fn(t)

    def close(self) -> None:
        pass


@contextmanager
def _pinned_env(threads: int):
    saved = {k: os.environ.get(k) for k in BLAS_ENV}
    os.environ.update({k: str(threads) for k in BLAS_ENV})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class ProcessExecutor:
    """A pool of ``workers`` spawned processes with BLAS pinned to one thread each.

    The environment is set while the pool starts its processes (they inherit it at spawn, before
    any import), then restored in the parent.
    """

    name = "processes"

    def __init__(self, workers: int, blas_threads_per_worker: int = 1):
        if workers < 1:
            raise InputError("--workers", f"got {workers}; expected a whole number >= 1")
        self.workers = workers
        ctx = multiprocessing.get_context("spawn")
        with _pinned_env(blas_threads_per_worker):
            self._pool = ctx.Pool(workers)

    def map_unordered(self, fn: Callable, tasks: Sequence) -> Iterator:
        return self._pool.imap_unordered(fn, tasks)

    def probe(self) -> list[dict]:
        """What each worker process sees (pid, BLAS threads, environment)."""
        return self._pool.map(_worker_probe, range(self.workers * 2), chunksize=1)

    def close(self) -> None:
        self._pool.close()
        self._pool.join()


class DaskExecutor:
    """Submit the chunks to a running Dask cluster (``dask.distributed``, extra
    ``raildyn[cluster]``).

    Parameters
    ----------
    scheduler : str or distributed.Client
        Scheduler address (``tcp://host:8786``) or an existing client.
    """

    name = "dask"

    def __init__(self, scheduler):
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--scheduler", "needs dask.distributed: pip install "
                             "'raildyn[cluster]'") from None
        if isinstance(scheduler, Client):
            self.client, self._own = scheduler, False
        else:
            try:
                self.client, self._own = Client(scheduler, timeout="10s"), True
            except (OSError, TimeoutError) as exc:
                raise InputError("--scheduler", f"cannot reach a Dask scheduler at "
                                 f"{scheduler!r}: {exc}") from None
        self.workers = max(1, sum(self.client.nthreads().values()))

    def map_unordered(self, fn: Callable, tasks: Sequence) -> Iterator:
        from distributed import as_completed
        futures = self.client.map(fn, list(tasks), pure=False)
        for fut in as_completed(futures):
            yield fut.result()

    def close(self) -> None:
        if self._own:
            self.client.close()


def make_executor(workers: int | None = None, scheduler=None, tasks: int | None = None):
    """Choose an executor: Dask when ``scheduler`` is given, else ``workers`` local processes
    (``None``: the number of CPUs; 1: this process).

    Local workers are capped at the CPU count and at the number of ``tasks`` when given: more
    processes than cores only compete for them, and a worker without a task only costs its
    start-up.
    """
    if scheduler is not None and workers is not None:
        raise InputError("--scheduler", "give either --workers or --scheduler, not both")
    if scheduler is not None:
        return DaskExecutor(scheduler)
    cpus = os.cpu_count() or 1
    n = cpus if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError("--workers", f"got {n!r}; expected a whole number >= 1")
    n = min(n, cpus, max(1, tasks) if tasks is not None else n)
    return SerialExecutor() if n == 1 else ProcessExecutor(n)


def chunk(items: Sequence[Any], size: int) -> Iterable[list]:
    for i in range(0, len(items), size):
        yield list(items[i:i + size])
