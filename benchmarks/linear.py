"""Benchmarks of the linear analyses, as ratios against bare LAPACK in the same process.

``modal``: one ``raildyn.modes`` call on the 13-car example description (assembly,
linearisation, eigen solution with shapes, left vectors, condition numbers, labels) divided by
one bare ``numpy.linalg.eig`` of a random real matrix of the same state size: ``ratio``, target
≤ 1.5 (issue vehicle-topology). Nothing is kept between calls: every call assembles the model.
Extra fields: ``ratio_1thread`` (the bare eig on one BLAS thread, as ``modes`` runs its dense
algebra) and ``ratio_assembled`` (``modes`` of the model assembled once: the analysis alone,
what each speed of a sweep over an assembled model costs).

``stability``: a 200-speed ``raildyn.stability`` divided by 200 bare ``numpy.linalg.eig``
calls. Target ≤ 2.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "talgo_like_13.toml"


def _best(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def modal(repeat: int = 15) -> dict:
    import raildyn
    train = raildyn.load(EXAMPLE)
    n = raildyn.assemble(train).n_states
    a = np.random.default_rng(0).normal(size=(n, n))
    from raildyn.threads import single_blas_thread
    model = raildyn.assemble(train)
    raildyn.modes(train, 50.0)           # warm caches (imports, the BLAS thread controller)
    t_modes = _best(lambda: raildyn.modes(train, 50.0), repeat)
    t_eig = _best(lambda: np.linalg.eig(a), repeat)
    with single_blas_thread():
        t_eig1 = _best(lambda: np.linalg.eig(a), repeat)
    t_assembled = _best(lambda: raildyn.modes(model, 50.0), repeat)
    return {"name": "modal", "states": n, "modes_s": t_modes, "bare_eig_s": t_eig,
            "ratio": t_modes / t_eig, "target_ratio": 1.5,
            "bare_eig_1thread_s": t_eig1, "ratio_1thread": t_modes / t_eig1,
            "modes_assembled_s": t_assembled, "ratio_assembled": t_assembled / t_eig}


def stability(repeat: int = 3) -> dict:
    import raildyn
    train = raildyn.load(EXAMPLE)
    n = raildyn.assemble(train).n_states
    speeds = np.linspace(10.0, 150.0, 200)
    rng = np.random.default_rng(0)
    mats = [rng.normal(size=(n, n)) for _ in range(200)]
    t_stab = _best(lambda: raildyn.stability(train, speeds), repeat)
    t_eig = _best(lambda: [np.linalg.eig(m) for m in mats], repeat)
    return {"name": "stability", "states": n, "speeds": 200, "stability_s": t_stab,
            "bare_eig_200_s": t_eig, "ratio": t_stab / t_eig, "target_ratio": 2.0}
