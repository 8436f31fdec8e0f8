"""Nonlinear study analyses, registered on import (:mod:`raildyn.studies.catalogue` imports
this module).

``simulation_summary``
    :func:`raildyn.simulate` of the case's train on the study's track at one speed (or target
    a_nc); records the maxima of its summary — Y/Q, ΔQ/Q, ΣY [N], carbody lateral
    acceleration [m/s²] — and the run's status.
``nonlinear_critical_speed``
    :func:`raildyn.nonlinear_stability.bifurcation_diagram` of the case (rig or train; a train
    runs on the study's track, or on a long straight when the study gives none), serially
    inside the case (the study parallelises over cases): nonlinear and linear critical speed,
    sub/supercritical, and the limit-cycle amplitudes per speed.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..spec.schema import Field, Table
from .analyses import Analysis, Output, _speed_range, _SpeedsField, register_analysis

__all__ = ["SUMMARY_KEYS"]

SUMMARY_KEYS = {"y_over_q": "1", "delta_q_over_q": "1", "sum_y_N": "N",
                "carbody_lateral_acc": "m/s^2"}
"""Keys of :meth:`raildyn.results.simulation.Simulation.maxima` recorded by
``simulation_summary`` (largest |value| over the run)."""


def _prepare_summary(options):
    if (options["speed"] is None) == (options["alat"] is None):
        raise InputError("analysis.speed", "give exactly one of speed [m/s] and alat "
                         "(target uncompensated acceleration) [m/s^2]")
    return options


def _run_summary(system, options, track):
    from ..simulation import simulate
    kw = {"contact": options["contact"]}
    if options["creep_law"]:
        kw["creep_law"] = options["creep_law"]
    sim = simulate(system, track, speed=options["speed"], alat=options["alat"],
                   t_end=options["t_end"], **kw)
    mx = sim.summary()["max"]
    out = {k: float(mx.get(k, math.nan)) for k in SUMMARY_KEYS}
    out["simulation_status"] = sim.status
    out["speed_run"] = sim.speed
    return out


register_analysis(Analysis(
    name="simulation_summary",
    options=Table({
        "speed": Field("float", "m/s", "running speed V", minimum=0.0, exclusive_minimum=True,
                       maximum=200.0, default=None),
        "alat": Field("float", "m/s^2", "target uncompensated acceleration in the arc "
                      "(instead of speed)", minimum=-3.0, maximum=3.0, default=None),
        "t_end": Field("float", "s", "simulated time (default: to the end of the track)",
                       minimum=0.0, exclusive_minimum=True, default=None),
        "contact": Field("choice", "", "contact model", choices=("table", "joly"),
                         default="table"),
        "creep_law": Field("str", "", "creep law name (default: the train's)", default=""),
    }),
    outputs={"y_over_q": Output("1", "largest |Y/Q| of any wheel"),
             "delta_q_over_q": Output("1", "largest |ΔQ/Q| of any wheel"),
             "sum_y_N": Output("N", "largest |ΣY| of any running gear"),
             "carbody_lateral_acc": Output("m/s^2", "largest |carbody lateral acceleration|"),
             "simulation_status": Output("", "completed or the stop event", kind="str"),
             "speed_run": Output("m/s", "speed of the run")},
    run=_run_summary, prepare=_prepare_summary, needs_track=True,
    doc="nonlinear simulation on the study's track: maxima of the safety summary"))


def _prepare_critical(options):
    out = _speed_range(options)
    a = options["amplitudes"]
    if len(a) != 2 or not 0 < a[0] < a[1] < 0.05:
        raise InputError("analysis.amplitudes", f"got {a!r}; expected [small, large] in m "
                         "with 0 < small < large < 0.05")
    return out


def _run_critical(system, options, track):
    from ..nonlinear_stability import bifurcation_diagram
    r = bifurcation_diagram(system, options["speeds"], tuple(options["amplitudes"]),
                            t_end=options["t_end"], track=track, contact=options["contact"],
                            creep_law=options["creep_law"] or None, workers=1)
    nan = lambda x: math.nan if x is None else float(x)   # noqa: E731
    return {"nonlinear_critical_speed": nan(r.nonlinear_critical_speed),
            "linear_critical_speed": nan(r.linear_critical_speed),
            "bifurcation": r.kind,
            "amplitude_small": np.asarray(r.amplitude[:, 0], float),
            "amplitude_large": np.asarray(r.amplitude[:, 1], float)}


register_analysis(Analysis(
    name="nonlinear_critical_speed",
    options=Table({
        "speeds": _SpeedsField("floats", "m/s", "speeds of the fixed-speed runs [m/s]"),
        "amplitudes": Field("floats", "m", "small and large initial lateral disturbance",
                            minimum=0.0, exclusive_minimum=True, default=[0.0005, 0.006]),
        "t_end": Field("float", "s", "simulated time per run", minimum=0.5, maximum=600.0,
                       default=10.0),
        "contact": Field("choice", "", "contact model", choices=("table", "joly"),
                         default="table"),
        "creep_law": Field("str", "", "creep law name (default Shen–Hedrick–Elkins or the "
                           "train's)", default=""),
    }),
    outputs={"nonlinear_critical_speed": Output("m/s", "lowest speed of the grid with a "
                                                "sustained limit cycle (NaN: none)"),
             "linear_critical_speed": Output("m/s", "linear critical speed it is compared "
                                             "with"),
             "bifurcation": Output("", "subcritical, supercritical or no limit cycle",
                                   kind="str"),
             "amplitude_small": Output("m", "limit-cycle amplitude from the small "
                                       "disturbance", ("speed",)),
             "amplitude_large": Output("m", "limit-cycle amplitude from the large "
                                       "disturbance", ("speed",))},
    run=_run_critical, prepare=_prepare_critical,
    coords=lambda o: {"speed": np.asarray(o["speeds"], float)},
    doc="nonlinear critical speed from a bifurcation diagram (rig or train)"))
