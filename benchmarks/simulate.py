"""Benchmark: nonlinear simulation speed (issue "nonlinear-sim", performance section).

* ``demo``: the 13-car train on ``examples/curve_R1500.toml`` at a_nc = 1.2 m/s², CVODE BDF on
  the numba kernel: simulated seconds per wall second (target ≥ 20, aim ≥ 100), over the first
  ``DEMO_T`` s (or until a stop event), best of ``DEMO_REPEATS`` identical runs (the slowest is
  reported too: on a shared machine the same run varies by up to 2× in wall time), with
  CVODE's counters (steps, right-hand sides, Jacobians, failures);
* ``baseline``: the same run with scipy's BDF (``solve_ivp``) and the same kernel executed as
  plain Python/numpy (the ``py_func`` of the kernel's
  two stages ``_forces`` and ``_accelerations``), over ``BASELINE_T`` s, and the ratio of the two
  rates (target ≥ 5);
* ``scaling``: wall time per simulated second for 7, 14, 28 and 56 rodales (end + k
  intermediate cars + end of the 5-car example) on the same curve with a longer initial
  straight (the 56-rodal train is 723 m long), started with a 2 mm lateral displacement of
  every coupling and rodal, and the log-log slope (target ≤ 1.3).

``run(quick=True)`` (``benchmarks/run.py simulate --quick``) runs short segments of each, for CI.
"""

from __future__ import annotations

import math
import time
import tomllib
from pathlib import Path

import numpy as np

EX = Path(__file__).resolve().parents[1] / "examples"
DEMO_T = 6.0
DEMO_REPEATS = 3
BASELINE_T = 0.05
SCALING_T = 1.0


def _demo(t_end=DEMO_T, repeats=DEMO_REPEATS):
    """The demo run ``repeats`` times (identical runs: same steps, same result); returns the
    last Simulation, the wall times [s] and CVODE's counters of one run."""
    from raildyn.simulation import NonlinearSystem, simulate
    from raildyn.simulation.integrate import integrate
    simulate(EX / "talgo_like_5.toml", EX / "curve_R1500.toml", alat=1.2, t_end=0.2)  # compile
    walls = []
    for _ in range(repeats):
        sim = simulate(EX / "talgo_like_13.toml", EX / "curve_R1500.toml", alat=1.2,
                       t_end=t_end)
        walls.append(sim.wall_s)
    from raildyn.simulation import static_equilibrium
    from raildyn.spec.train import load
    from raildyn.track.spec import load_track
    system = NonlinearSystem(load(EX / "talgo_like_13.toml"),
                             load_track(EX / "curve_R1500.toml"), sim.speed)
    stats = integrate(system, static_equilibrium(system, 0.0), t_end)["solver_stats"]
    return sim, walls, stats


def _baseline(speed, t_end=BASELINE_T):
    from scipy.integrate import solve_ivp
    from raildyn.simulation import NonlinearSystem, static_equilibrium
    from raildyn.simulation import nonlinear as nl
    from raildyn.spec.train import load
    from raildyn.track.spec import load_track
    system = NonlinearSystem(load(EX / "talgo_like_13.toml"), load_track(EX / "curve_R1500.toml"),
                             speed)
    x0 = static_equilibrium(system, 0.0)
    q, v, s = system.unpack(x0)
    x0 = system.pack(q + 1e-3, v, s)
    a = system.arrays
    forces, accel = nl._forces.py_func, nl._accelerations.py_func
    n = system.train.n_rodales
    nd = system.ndof
    work = system._work
    perm = a["perm"]

    def fun(t, x):
        # nl.rhs_core with its two top-level stages run as plain Python (their small helpers
        # compiled, as in the kernel before it was split)
        out = np.empty(system.n_states)
        forces(float(t), np.ascontiguousarray(x), a["fp"], a["ip"], a["cars"], a["rods"],
               a["gstart"], a["gcoef"], a["ends"], a["ld_v"], a["ld_f"], a["s0"],
               a["track_arrays"], a["tab_x0"], a["tab_dx"], a["tab_c"], a["pos_q"], a["pos_v"],
               a["pos_s"], system.law, out, work, system._diag_w, system._diag_r, 0, False, 0)
        accel(work, a["mband0"], a["bw"], perm, n, nd, 3 * n - 1)
        p = perm[:nd]
        out[a["pos_q"][p]] = work[1, p]
        out[a["pos_v"][p]] = work[4, :nd]
        out[a["pos_s"][:system.n_internal]] = work[3, :system.n_internal]
        return out

    from raildyn.simulation.integrate import _default_atol
    t0 = time.perf_counter()
    sol = solve_ivp(fun, (0.0, t_end), x0, method="BDF", rtol=1e-6,
                    atol=_default_atol(system))
    wall = time.perf_counter() - t0
    return t_end / wall, sol.nfev


def _scaling(sizes=(7, 14, 28, 56), t_end=SCALING_T):
    from raildyn.simulation import simulate
    from raildyn.spec.train import parse
    from raildyn.track.spec import load_track, parse_track
    raw_t = tomllib.loads((EX / "curve_R1500.toml").read_text())
    raw_t["segments"][0]["length"] = 800.0
    track = parse_track(raw_t)
    raw = tomllib.loads((EX / "talgo_like_5.toml").read_text())
    out = {}
    for n_rod in sizes:
        raw["composition"] = ["end", f"intermediate*{n_rod - 3}", "end"]
        train = parse(raw)
        raw_t2 = dict(raw_t)
        raw_t2["perturbation"] = {"kind": "initial_displacement", "amplitude": 0.002}
        tr2 = parse_track(raw_t2)
        sim = simulate(train, tr2, speed=50.0, t_end=t_end, output_rate=20.0,
                       events={"table_range": False, "nadal_duration": None})
        out[n_rod] = sim.wall_s / sim.simulated_s
    x = np.log(list(out)); y = np.log(list(out.values()))
    slope = float(np.polyfit(x, y, 1)[0])
    return out, slope


def run(quick: bool = False) -> dict:
    """The three measurements; ``quick`` (CI, < 20 s): one 1 s demo segment, a 0.01 s
    baseline and the scaling over 7 and 14 rodales for 0.2 s."""
    if quick:
        sim, walls, stats = _demo(1.0, 1)
        base_rate, nfev = _baseline(sim.speed, 0.01)
        scaling, slope = _scaling((7, 14), 0.2)
    else:
        sim, walls, stats = _demo()
        base_rate, nfev = _baseline(sim.speed)
        scaling, slope = _scaling()
    rate = sim.simulated_s / min(walls)
    return {
        "quick": quick,
        "demo_status": sim.status,
        "demo_simulated_s": sim.simulated_s,
        "demo_wall_s": min(walls),
        "demo_wall_s_all_repeats": walls,
        "demo_solver_stats": stats,
        "simulated_s_per_wall_s": rate,
        "simulated_s_per_wall_s_slowest_repeat": sim.simulated_s / max(walls),
        "baseline_scipy_bdf_numpy_simulated_s_per_wall_s": base_rate,
        "baseline_rhs_calls": int(nfev),
        "speedup_vs_baseline": rate / base_rate,
        "wall_s_per_simulated_s": {str(k): v for k, v in scaling.items()},
        "scaling_loglog_slope": slope,
    }


if __name__ == "__main__":
    import json
    print(json.dumps(run(), indent=1))
