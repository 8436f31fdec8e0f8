"""Time integration of the nonlinear model: SUNDIALS CVODE (BDF) or scipy LSODA, stop events.

CVODE (SUNDIALS, as shipped by scikit-sundae) integrates with BDF orders 1–5, Newton
iterations and CVODE's banded linear solver (the state is ordered by station; the band covers
``jacobian_band_stations`` stations on each side, enough for the exponentially decaying
coupling through the inverse mass matrix). The Jacobian is by default the coloured
finite-difference one of :meth:`NonlinearSystem.jac` (one compiled call, ~40 force evaluations
whatever the train length), or CVODE's own banded difference quotient
(``jacobian="difference-quotient"``, one Python right-hand-side call per band group,
2·half_band + 1 of them). For the train model CVODE is driven directly by default
(:mod:`raildyn.simulation.cvode_direct`: compiled callbacks, no Python between output times,
the Jacobian reused for up to :data:`JACOBIAN_REUSE` steps), otherwise through scikit-sundae's
Python interface (``backend``). ``method="lsoda"`` uses ``scipy.integrate.solve_ivp`` as a
cross-check. Output is taken at a fixed rate (one compiled call per output point); after every
output point the stop events are checked (so their time resolution is the output interval):

* ``table_range``: a rodal's lateral displacement relative to the rail beyond the contact
  table (the rigid-contact tables end there: flange climbing or a table that is too short);
* ``nadal``: Y/Q of a wheel above its Nadal limit for longer than ``nadal_duration``;
* ``divergence``: a non-finite state or a rodal displacement above ``divergence_limit``;
* ``lift_off``: a wheel's vertical or normal force is ≤ 0 (ΔQ/Q reaches 1): the rigid-contact
  model, whose contact constraint keeps every wheel on its rail, is no longer valid (on by
  default, ``lift_off``);
* ``delta_q``: optional, ΔQ/Q = (Q0 − Q)/Q0 of a wheel at or above ``delta_q_limit``;
* ``prudhomme``: optional (``prudhomme``), |ΣY| of a running gear above its Prud'homme limit
  10 kN + P/3 (P its static axle load, the ``prudhomme_limit`` of the outputs);
* ``solver_failure``: the integrator gave up (its message is kept).

The messages name the quantity and its value, the rodal and wheel, the time and the track
position of the rodal's coupling.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from ..contact.criteria import nadal_limit  # re-exported: the stop event uses it
from ..errors import InputError
from ..progress import Progress
from .events import Events, _scan_events
from .system import NonlinearSystem

__all__ = ["Events", "integrate", "METHODS", "nadal_limit"]

METHODS = ("cvode", "lsoda")
BACKENDS = ("auto", "direct", "sksundae")
JACOBIAN_REUSE = 200
"""Steps between two Jacobian evaluations of the direct CVODE backend when nothing forces one
sooner (CVODE's ``msbj``, 51 by default): a Newton iteration that converges badly makes CVODE
evaluate it at once, so a longer reuse costs nothing in accuracy; on the demo run it halves
the Jacobian evaluations (67 → 30 in the first 6 s) with the same number of Newton iterations."""
JACOBIANS = ("coloured", "difference-quotient")
"""CVODE's Jacobian: ``coloured`` (:meth:`NonlinearSystem.jac`, one compiled call) or
CVODE's own banded ``difference-quotient`` (one right-hand-side call per band group)."""


def _stop(system, x, diag_w, diag_r, ev, state, dt, t):
    """The stop events the system declares (``system.stop_events``: :class:`StopEvent`s with
    ``check(system, x, wheel, body, events, state, dt, t) -> (kind, message) | None``),
    checked in order."""
    for event in system.stop_events:
        stop = event.check(system, x, diag_w, diag_r, ev, state, dt, t)
        if stop:
            return stop
    return None


def integrate(system: NonlinearSystem, x0, t_end: float, *, method: str = "cvode",
              output_rate: float = 100.0, events=None, rtol: float = 1e-6,
              atol: float | None = None, progress: bool = False, max_step: float = 0.0,
              jacobian: str = "coloured", max_order: int | None = None,
              backend: str = "auto"):
    """Integrate ``system`` from state ``x0`` at t = 0 to ``t_end``.

    ``max_order``: highest BDF order of CVODE (1–5). Default (None): 2 for ``rtol`` ≥ 1e-8,
    5 for tighter tolerances. Order 2 keeps the A-stable orders: in flange contact the model
    has lightly damped high-frequency modes (the demo train on the R = 1500 m curve: 119 Hz
    with a damping ratio of 0.024), close to the imaginary axis where BDF orders 3–5 are
    unstable for h|λ| of order 1, so that at orders up to 5 CVODE (whose stability-limit
    detection scikit-sundae does not expose) takes steps limited by stability; the demo
    needs about 15 % fewer right-hand-side calls at order 2. At tight tolerances accuracy
    limits the steps and the higher orders are much cheaper.

    ``backend`` (CVODE only): ``"direct"`` drives SUNDIALS through
    :mod:`raildyn.simulation.cvode_direct` (compiled callbacks, no Python between output
    times; Jacobian kept for up to :data:`JACOBIAN_REUSE` steps), ``"sksundae"`` through
    scikit-sundae's Python callbacks (also the only one for ``jacobian="difference-quotient"``
    and for systems other than :class:`NonlinearSystem`), ``"auto"`` (default) the direct one
    where it is available. Both run the same CVODE with the same kernel.

    ``progress``: draw a progress bar with the simulated distance on stderr
    (:class:`raildyn.progress.Progress`; the CLI enables it only on a terminal).

    Returns
    -------
    dict with ``t`` (n_out,), ``x`` (n_out, n_states), ``wheel`` (n_out, N, 2, k),
    ``rodal`` (n_out, N, k), ``xdot`` (n_out, n_states), ``status`` ("completed" or a reason),
    ``message``, ``wall_s`` (wall time of the integration loop: a first run's compilation of
    the direct backend's callbacks and of the output step is not counted), ``backend``
    ("cvode-direct", "cvode" or "lsoda") and
    ``solver_stats`` (CVODE's counters with the direct backend, else empty).
    """
    if method not in METHODS:
        raise InputError("method", f"got {method!r}; expected one of {', '.join(METHODS)}")
    if max_order is None:
        max_order = 2 if rtol >= 1e-8 else 5
    if not (isinstance(max_order, (int, np.integer)) and 1 <= max_order <= 5):
        raise InputError("max_order", f"got {max_order!r}; expected an integer BDF order "
                         "from 1 to 5")
    if jacobian not in JACOBIANS:
        raise InputError("jacobian", f"got {jacobian!r}; expected one of "
                         f"{', '.join(JACOBIANS)}")
    if backend not in BACKENDS:
        raise InputError("backend", f"got {backend!r}; expected one of {', '.join(BACKENDS)}")
    ev = Events.from_any(events)
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (system.n_states,):
        raise InputError("x0", f"has shape {x0.shape}; the system has {system.n_states} states")
    if hasattr(system, "reset"):
        system.reset()          # a system's own warm-start memory (e.g. TopologySystem)
    if isinstance(system, NonlinearSystem):
        # the kernel keeps warm starts (normal forces, creep slopes) between calls: start
        # every run from the same memory so that a run is reproducible
        system._work[:] = 0.0
    dt = 1.0 / output_rate
    n_out = int(math.floor(t_end * output_rate + 1e-9)) + 1
    times = np.arange(n_out) * dt
    if atol is None:
        atol = _default_atol(system)
    n = system.train.n_rodales
    X = np.zeros((n_out, system.n_states))
    XD = np.zeros_like(X)
    W = np.zeros((n_out, n, 2, len(_wheel_cols())))
    R = np.zeros((n_out, n, len(_rodal_cols())))
    bar = Progress("simulate", progress, unit=" m")
    total = system.speed * t_end
    state = {"nadal": np.zeros((n, 2))}
    status, message = "completed", "the run reached t_end"

    if hasattr(system, "record"):        # one compiled call per output point
        def record(k, x):
            system.record(times[k], x, k, X, XD, W, R)
            return W[k], R[k]
    else:
        def record(k, x):
            xd, dw, dr, _ = system.diagnostics(times[k], x)
            X[k], XD[k], W[k], R[k] = x, xd, dw, dr
            return dw, dr

    # the first output point and a no-op event scan also compile (or load from numba's
    # cache) their kernels on a first run, before the clock starts
    dw, dr = record(0, np.asarray(x0, float))
    _scan_events(X[0], W[0], R[0], math.inf, math.inf, 0.0, state["nadal"], 0.0, -1.0)
    k_done = 1
    stats = {}
    if method == "cvode":
        direct = _use_direct(system, backend, jacobian)
        if direct:
            from .cvode_direct import DirectCVODE
            solver = DirectCVODE(system, np.asarray(x0, float), rtol=rtol, atol=atol,
                                 max_order=int(max_order), max_step=max_step,
                                 max_num_steps=20000, jacobian_reuse=JACOBIAN_REUSE)

            def advance(tk):
                flag, y = solver.advance(tk)
                return flag >= 0, (solver.flag_name(flag) if flag < 0 else ""), y
        else:
            from sksundae.cvode import CVODE
            hb = system.half_band
            jacfn = system.jac if jacobian == "coloured" else None
            solver = CVODE(system.rhs, method="BDF", rtol=rtol, atol=atol, linsolver="band",
                           lband=hb, uband=hb, max_num_steps=20000, max_step=max_step,
                           max_order=int(max_order), jacfn=jacfn)
            solver.init_step(0.0, np.asarray(x0, float))

            def advance(tk):
                res = solver.step(tk)
                return res.success, str(res.message), res.y
    else:
        from scipy.integrate import solve_ivp
        direct = False
        current = {"t": 0.0, "x": np.asarray(x0, float)}

        def advance(tk):
            sol = solve_ivp(system.fun, (current["t"], tk), current["x"], method="LSODA",
                            rtol=rtol, atol=atol, t_eval=[tk])
            if sol.success:
                current["t"], current["x"] = tk, sol.y[:, -1]
            return sol.success, str(sol.message), current["x"]
    t0 = _time.perf_counter()
    try:
        for k in range(1, n_out):
            ok, msg, y = advance(times[k])
            if not ok:
                status, message = "solver_failure", msg
                break
            dw, dr = record(k, np.asarray(y, float).ravel())
            k_done = k + 1
            stop = _stop(system, X[k], dw, dr, ev, state, dt, times[k])
            if stop:
                status, message = stop
                break
            bar(system.speed * times[k], total)
    finally:
        if direct:
            stats = solver.stats()
            solver.close()
    bar(system.speed * times[k_done - 1], total)
    bar.close()
    wall = _time.perf_counter() - t0
    s = slice(0, k_done)
    return dict(t=times[s], x=X[s], xdot=XD[s], wheel=W[s], rodal=R[s], status=status,
                message=message, wall_s=wall, solver_stats=stats,
                backend=("cvode-direct" if direct else method))


def _use_direct(system, backend, jacobian):
    """Whether the run uses :mod:`raildyn.simulation.cvode_direct` (``backend="direct"``
    raises with the reason when it cannot)."""
    if backend == "sksundae":
        return False
    from .cvode_direct import available
    ok, why = available()
    if not (isinstance(system, NonlinearSystem) or hasattr(system, "direct_callbacks")):
        ok, why = False, f"it runs the train kernel only, not a {type(system).__name__}"
    elif jacobian != "coloured":
        ok, why = False, "it uses the coloured Jacobian only"
    if backend == "direct" and not ok:
        raise InputError("backend", f"the direct CVODE backend is not available: {why}")
    return ok


def _default_atol(system):
    """Absolute tolerances per state: 1e-7 m (rad) on positions, 1e-5 on velocities."""
    a = system.arrays
    atol = np.full(system.n_states, 1e-7)
    atol[a["pos_v"]] = 1e-5
    if system.n_internal:
        atol[a["pos_s"][:system.n_internal]] = 1e-7
    return atol


def _wheel_cols():
    from .nonlinear import DIAG_WHEEL
    return DIAG_WHEEL


def _rodal_cols():
    from .nonlinear import DIAG_RODAL
    return DIAG_RODAL
