"""Benchmark: the topology kernel against the Talgo kernel (issue 9, performance section).

The 5-car Talgo set of ``examples/talgo_like_5.toml`` on ``examples/curve_R1500.toml`` at
a_nc = 1.2 m/s² (the demo's speed), from the static equilibrium on the initial straight for
``T_END`` s, CVODE BDF with the default tolerances, through

* ``talgo``: the Talgo kernel (:class:`raildyn.simulation.NonlinearSystem`) with its direct
  CVODE backend (compiled callbacks, coloured Jacobian);
* ``talgo-sksundae``: the same kernel through scikit-sundae's Python callbacks;
* ``topology``: the topology kernel (:class:`raildyn.simulation.topology_system.
  TopologySystem`, the same set built as a topology) with the direct CVODE backend
  (:mod:`raildyn.simulation.topology_direct`);
* ``topology-sksundae``: the topology kernel through scikit-sundae.

Reported: simulated seconds per wall second of each (best of ``REPEATS``; compilation is done
by a first short run and not counted) and the ratio topology / talgo in the same process; a
second row does the same with the 13-car set of ``examples/talgo_like_13.toml`` (the demo
train; direct backends only), with CVODE's step counts; ``scaling``: wall time per simulated
second for 7, 14, 28 and 56 running gears (2 s each) and its log-log slope against the
number of bodies; ``power_heads``: the 13-car set between power cars on the same curve.
"""

from __future__ import annotations

from pathlib import Path

EX = Path(__file__).resolve().parents[1] / "examples"
T_END = 6.0
REPEATS = 3


def _row(example, backends, quick):
    from raildyn.model.builders.talgo import assemble_talgo
    from raildyn.simulation import NonlinearSystem, resolve_speed, static_equilibrium
    from raildyn.simulation.integrate import integrate
    from raildyn.simulation.topology_system import TopologySystem
    from raildyn.spec.train import load
    from raildyn.track.spec import load_track
    train = load(EX / example)
    track = load_track(EX / "curve_R1500.toml")
    speed = resolve_speed(track, alat=1.2)
    t_end = 0.5 if quick else T_END
    repeats = 1 if quick else REPEATS
    systems = {"talgo": (NonlinearSystem(train, track, speed), dict(backend="direct")),
               "talgo-sksundae": (NonlinearSystem(train, track, speed),
                                  dict(backend="sksundae")),
               "topology": (TopologySystem(assemble_talgo(train), track, speed),
                            dict(backend="direct")),
               "topology-sksundae": (TopologySystem(assemble_talgo(train), track, speed),
                                     dict(backend="sksundae"))}
    row = {"name": example.removesuffix(".toml"), "speed": speed, "t_end": t_end}
    for name, (system, kw) in systems.items():
        if name not in backends:
            continue
        x0 = static_equilibrium(system, 0.0)
        integrate(system, x0, 0.05, **kw)                 # compile / load the kernels
        best = None
        for _ in range(repeats):
            r = integrate(system, x0, t_end, **kw)
            simulated = float(r["t"][-1])
            rate = simulated / r["wall_s"]
            best = rate if best is None else max(best, rate)
        row[f"{name}_status"] = r["status"]
        row[f"{name}_sim_s_per_wall_s"] = best
        if r["solver_stats"]:
            row[f"{name}_steps"] = r["solver_stats"]["steps"]
    row["ratio_topology_over_talgo"] = row["topology_sim_s_per_wall_s"] / row[
        "talgo_sim_s_per_wall_s"]
    if "topology-sksundae" in backends:
        row["ratio_sksundae_topology_over_talgo"] = row[
            "topology-sksundae_sim_s_per_wall_s"] / row["talgo-sksundae_sim_s_per_wall_s"]
    return row


def run(quick: bool = False):
    rows = [_row("talgo_like_5.toml", ("talgo", "talgo-sksundae", "topology",
                                       "topology-sksundae"), quick)]
    if not quick:
        rows.append(_row("talgo_like_13.toml", ("talgo", "topology"), quick))
        rows.append(scaling())
        rows.append(power_heads())
    return rows


def scaling(sizes=(7, 14, 28, 56), t_end=2.0):
    """Wall time per simulated second of the topology kernel (direct CVODE) for sets of
    ``sizes`` running gears (end + intermediate cars + end of the 5-car example) on
    ``examples/curve_R1500.toml`` with a longer initial straight, from a 2 mm lateral
    displacement of every coordinate, and the log-log slope against the number of bodies."""
    import math
    import tomllib

    import numpy as np

    from raildyn.model.builders.talgo import assemble_talgo
    from raildyn.simulation import static_equilibrium
    from raildyn.simulation.integrate import integrate
    from raildyn.simulation.topology_system import TopologySystem
    from raildyn.spec.train import parse
    from raildyn.track.spec import parse_track
    raw_track = tomllib.loads((EX / "curve_R1500.toml").read_text())
    raw_track["segments"][0]["length"] = 800.0
    track = parse_track(raw_track)
    raw = tomllib.loads((EX / "talgo_like_5.toml").read_text())
    row = {"name": "topology-scaling"}
    bodies, cost = [], []
    for n in sizes:
        raw["composition"] = ["end", f"intermediate*{n - 3}", "end"]
        model = assemble_talgo(parse(raw))
        system = TopologySystem(model, track, 50.0, rear_position=10.0)
        x0 = static_equilibrium(system, 0.0)
        q, v, s = system.unpack(x0)
        x1 = system.pack(q + 2e-3 * (np.array(system.reduction.units) == "m"), v, s)
        integrate(system, x1, 0.02)
        r = integrate(system, x1, t_end)
        bodies.append(len(model.reduction.topology.bodies))
        cost.append(r["wall_s"] / float(r["t"][-1]))
        row[f"wall_per_sim_s_{n}"] = cost[-1]
    row["loglog_slope"] = float(np.polyfit(np.log(bodies), np.log(cost), 1)[0]) if len(
        sizes) > 1 else math.nan
    return row


def power_heads(t_end=T_END, repeats=2):
    """The 13-car set between two power cars (``examples/talgo_like_13_power_heads.toml``,
    208 m) on ``examples/curve_R1500.toml`` with its initial straight lengthened to 300 m (the
    set is longer than the 200 m straight) at a_nc = 1.2 m/s², from its static equilibrium,
    direct CVODE backend: simulated s per wall s (issue vehicle-topology: target ≥ 30)."""
    import tomllib
    from raildyn.model.assembly import assemble
    from raildyn.simulation import resolve_speed, static_equilibrium
    from raildyn.simulation.integrate import integrate
    from raildyn.simulation.topology_system import TopologySystem
    from raildyn.spec.train import NonlinearData
    from raildyn.spec.vehicles import load
    from raildyn.track.spec import parse_track
    raw = tomllib.loads((EX / "curve_R1500.toml").read_text())
    raw["segments"][0]["length"] = 300.0
    track = parse_track(raw)
    speed = resolve_speed(track, alat=1.2)
    system = TopologySystem(assemble(load(EX / "talgo_like_13_power_heads.toml")), track, speed,
                            nonlinear=NonlinearData())
    x0 = static_equilibrium(system, 0.0)
    integrate(system, x0, 0.05)
    best, r = None, None
    for _ in range(repeats):
        r = integrate(system, x0, t_end)
        rate = float(r["t"][-1]) / r["wall_s"]
        best = rate if best is None else max(best, rate)
    return {"name": "talgo_like_13_power_heads", "speed": speed, "status": r["status"],
            "states": system.n_states, "half_band": system.half_band,
            "sim_s_per_wall_s": best, "steps": r["solver_stats"].get("steps", 0)}
