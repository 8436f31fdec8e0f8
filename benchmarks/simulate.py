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
* ``irregular``: the 13-car set with restrained ends (the free-ended set diverges at its
  leading end at every speed, docs/findings.md) at ``IRREGULAR_SPEED`` over 2 km of straight
  track with ERRI B176 high-level irregularities in all four channels, synthesised here as a
  sum of ``IRREGULAR_HARMONICS`` random-phase harmonics per channel (wavelengths 3–150 m,
  amplitudes √(2 S(Ω) ΔΩ) from :func:`raildyn.track.spectra.track_psd`, seed 1), with the
  default sensors: simulated seconds per wall second (target ≥ 20, aim ≥ 50);
* ``scaling``: wall time per simulated second for 7, 14, 28 and 56 rodales (end + k
  intermediate cars + end of the 5-car example) on the same curve with a longer initial
  straight (the 56-rodal train is 723 m long), started with a 2 mm lateral displacement of
  every coupling and rodal, and the log-log slope (target ≤ 1.3).

* ``power_heads``: the 13-car set between two power cars (examples/talgo_like_13_power_heads.toml,
  the topology kernel) on ``examples/curve_R1500_power_heads.toml`` (the same circuit with an
  initial straight that holds the consist) at a_nc = 1.2 m/s² over the first ``DEMO_T`` s:
  simulated seconds per wall second (issue vehicle-topology: target ≥ 30, aim ≥ 100), best of
  ``DEMO_REPEATS``, next to the free set's ``demo`` figure measured in the same process.

``run(quick=True)`` (``benchmarks/run.py simulate --quick``) runs short segments of each, for CI.
"""

from __future__ import annotations

import time
import tomllib
from pathlib import Path

import numpy as np

EX = Path(__file__).resolve().parents[1] / "examples"
DEMO_T = 6.0
DEMO_REPEATS = 3
BASELINE_T = 0.05
SCALING_T = 1.0
IRREGULAR_LENGTH = 2000.0      # m run by the leading coupling
IRREGULAR_SPEED = 30.0         # m/s: below the restrained set's snaking onset (32 m/s)
IRREGULAR_HARMONICS = 1500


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


def _power_heads(t_end=DEMO_T, repeats=DEMO_REPEATS):
    """The power-head set's curve run ``repeats`` times; (last Simulation, wall times [s])."""
    from raildyn.simulation import simulate
    from raildyn.spec.vehicles import load
    consist = load(EX / "talgo_like_13_power_heads.toml")
    track = EX / "curve_R1500_power_heads.toml"
    simulate(consist, track, alat=1.2, t_end=0.1)             # compile / load the caches
    walls = []
    for _ in range(repeats):
        sim = simulate(consist, track, alat=1.2, t_end=t_end)
        walls.append(sim.wall_s)
    return sim, walls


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


def b176_high_irregularities(length, step=0.25, seed=1, n=IRREGULAR_HARMONICS):
    """Random-phase sum of harmonics with the ERRI B176 high-level one-sided PSDs (Ω in
    rad/m, m²/(rad/m)): x(s) = Σ √(2 S(Ω_k) ΔΩ) cos(Ω_k s + φ_k), Ω_k uniform over
    2π/150 … 2π/3 rad/m, φ_k uniform random (variance Σ S ΔΩ ≈ ∫ S dΩ over the band). The
    benchmark's own synthesis, not the library's."""
    from raildyn.track.irregularities import Irregularities
    from raildyn.track.spectra import CHANNELS, track_psd
    rng = np.random.default_rng(seed)
    s = np.arange(0.0, length + step, step)
    lo, hi = 2 * np.pi / 150.0, 2 * np.pi / 3.0
    d_omega = (hi - lo) / n
    omega = lo + d_omega * (np.arange(n) + 0.5)
    out = {}
    for ch in CHANNELS:
        amp = np.sqrt(2.0 * track_psd("B176-high", ch, omega) * d_omega)
        ph = rng.uniform(0.0, 2 * np.pi, n)
        x = np.zeros_like(s)
        for k in range(0, n, 100):              # chunks: (100, n_s) at a time
            sl = slice(k, k + 100)
            x += amp[sl] @ np.cos(np.outer(omega[sl], s) + ph[sl, None])
        out[ch] = x
    return Irregularities(s, out["alignment"], out["level"], out["cross_level"],
                          out["gauge"], f"B176-high, {n} random-phase harmonics, seed {seed}")


def _irregular(distance=IRREGULAR_LENGTH, speed=IRREGULAR_SPEED):
    """The 13-car set (restrained ends) over ``distance`` of B176-high straight track."""
    from raildyn.simulation import simulate
    from raildyn.spec.train import parse
    from raildyn.track.kinematics import coupling_offsets
    from raildyn.track.spec import parse_track
    raw = tomllib.loads((EX / "talgo_like_13.toml").read_text())
    end = dict(condition="restrained", lateral_stiffness=2e6, lateral_damping=2e5,
               yaw_stiffness=5e7, yaw_damping=1e6)
    raw["rear_end"], raw["front_end"] = dict(end), dict(end)
    train = parse(raw)
    front = float(coupling_offsets([c.length for c in train.cars])[-1])
    length = front + distance
    track = parse_track({"name": "straight, B176 high", "gauge": 1.435,
                         "contact_distance": 1.5, "friction": 0.3,
                         "rails": {"profile": "UIC60", "inclination": "1/40"},
                         "segments": [{"type": "straight", "length": length}]})
    irr = b176_high_irregularities(length)
    sim = simulate(train, track, speed=speed, t_end=distance / speed, irregularities=irr)
    acc = sim.dataset["sensor_acceleration"]
    steady = acc.sel(time=slice((front + 100.0) / speed, None))
    return sim, {"irregular_rms_m": {ch: float(np.std(getattr(irr, ch)))
                                     for ch in ("alignment", "level", "cross_level", "gauge")},
                 "sensor_rms_m_s2_max": {ax: float(steady.sel(axis=ax).std("time").max())
                                         for ax in ("lateral", "vertical")}}


def _scaling(sizes=(7, 14, 28, 56), t_end=SCALING_T):
    from raildyn.simulation import simulate
    from raildyn.spec.train import parse
    from raildyn.track.spec import parse_track
    raw_t = tomllib.loads((EX / "curve_R1500.toml").read_text())
    raw_t["segments"][0]["length"] = 800.0       # (the longer initial straight)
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
    """The four measurements; ``quick`` (CI, < 20 s): one 1 s demo segment, a 0.01 s
    baseline, the scaling over 7 and 14 rodales for 0.2 s and 60 m of irregular track."""
    if quick:
        sim, walls, stats = _demo(1.0, 1)
        base_rate, nfev = _baseline(sim.speed, 0.01)
        scaling, slope = _scaling((7, 14), 0.2)
        irr_sim, irr_info = _irregular(60.0)
        ph_sim, ph_walls = _power_heads(0.5, 1)
    else:
        sim, walls, stats = _demo()
        base_rate, nfev = _baseline(sim.speed)
        scaling, slope = _scaling()
        irr_sim, irr_info = _irregular()
        ph_sim, ph_walls = _power_heads()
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
        "irregular_status": irr_sim.status,
        "irregular_speed_m_s": irr_sim.speed,
        "irregular_simulated_s": irr_sim.simulated_s,
        "irregular_wall_s": irr_sim.wall_s,
        "irregular_simulated_s_per_wall_s": irr_sim.simulated_s / irr_sim.wall_s,
        "irregular_solver_stats": irr_sim.dataset.attrs["integrator_stats"],
        **{f"irregular_{k}": v for k, v in irr_info.items()},
        "power_heads_status": ph_sim.status,
        "power_heads_simulated_s": ph_sim.simulated_s,
        "power_heads_wall_s_all_repeats": ph_walls,
        "power_heads_simulated_s_per_wall_s": ph_sim.simulated_s / min(ph_walls),
        "power_heads_integrator_backend": ph_sim.dataset.attrs["integrator_backend"],
    }


if __name__ == "__main__":
    import json
    print(json.dumps(run(), indent=1))
