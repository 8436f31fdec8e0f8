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
from dataclasses import dataclass

import numba
import numpy as np

from ..errors import InputError
from ..contact.criteria import nadal_limit  # re-exported: the stop event uses it
from ..progress import Progress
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


@dataclass(frozen=True)
class Events:
    """Stop conditions of a run.

    Attributes
    ----------
    table_range : bool
        Stop when a rodal leaves the contact table's range.
    nadal_duration : float or None
        Stop when a wheel's Y/Q stays above its Nadal limit for longer than this [s];
        None: do not stop.
    divergence_limit : float
        Stop when a rodal's lateral displacement exceeds this [m] or the state is not finite.
    lift_off : bool
        Stop when a wheel lifts off its rail (vertical or normal force ≤ 0, ΔQ/Q ≥ 1).
    delta_q_limit : float or None
        Stop when a wheel's unloading ΔQ/Q reaches this [-] (e.g. 0.6); None: do not stop.
    prudhomme : bool
        Stop when a running gear's |ΣY| exceeds its Prud'homme limit 10 kN + P/3.
    """

    table_range: bool = True
    nadal_duration: float | None = 0.05
    divergence_limit: float = 0.05
    lift_off: bool = True
    delta_q_limit: float | None = None
    prudhomme: bool = False

    @classmethod
    def from_any(cls, events) -> "Events":
        if events is None:
            return cls()
        if isinstance(events, Events):
            return events
        if isinstance(events, dict):
            allowed = ("table_range", "nadal_duration", "divergence_limit", "lift_off",
                       "delta_q_limit", "prudhomme")
            unknown = sorted(set(events) - set(allowed))
            if unknown:
                raise InputError(f"events.{unknown[0]}", "unknown event option; allowed: "
                                 + ", ".join(allowed))
            ev = cls(**events)
            if ev.delta_q_limit is not None and (
                    isinstance(ev.delta_q_limit, bool)
                    or not isinstance(ev.delta_q_limit, (int, float))
                    or not 0.0 < ev.delta_q_limit <= 1.0):
                raise InputError("events.delta_q_limit", f"got {ev.delta_q_limit!r}; expected "
                                 "a ratio ΔQ/Q in (0, 1] or None")
            if ev.nadal_duration is not None and not ev.nadal_duration >= 0:
                raise InputError("events.nadal_duration", f"got {ev.nadal_duration!r}; "
                                 "expected a duration >= 0 s or None")
            if not ev.divergence_limit > 0:
                raise InputError("events.divergence_limit", f"got {ev.divergence_limit!r}; "
                                 "expected a displacement > 0 m")
            return ev
        raise InputError("events", f"got {events!r}; expected None, an Events or a dict")


@numba.njit(cache=True)
def _scan_events(x, diag_w, diag_r, table_limit, divergence_limit, nadal_lim, timer, dt,
                 nadal_duration):
    """Compiled core of :func:`_check_events`: (code, rodal, wheel) with code 0 (none),
    1 (state not finite), 2 (table range: first rodal beyond ``table_limit``), 3 (divergence:
    largest displacement), 4 (Nadal: longest exceedance; ``nadal_duration`` < 0 disables it).
    Advances the Nadal timers by ``dt``."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return 1, 0, 0
    n = diag_r.shape[0]
    jmax = 0
    umax = -1.0
    for j in range(n):
        au = abs(diag_r[j, 4])
        if au > table_limit:
            return 2, j, 0
        if au > umax:
            umax, jmax = au, j
    if umax > divergence_limit:
        return 3, jmax, 0
    if nadal_duration < 0.0:
        return 0, 0, 0
    tmax, jt, wt = -1.0, 0, 0
    for j in range(n):
        for w in range(2):
            Q = diag_w[j, w, 0]
            # Y/Q above the limit, a wheel without a positive Q counting as above it
            if diag_w[j, w, 1] > nadal_lim * Q or not Q > 0.0:
                timer[j, w] += dt
            else:
                timer[j, w] = 0.0
            if timer[j, w] > tmax:
                tmax, jt, wt = timer[j, w], j, w
    if tmax > nadal_duration:
        return 4, jt, wt
    return 0, 0, 0


def _where(system, j, t):
    """``" at t = … s, s = … m"``: the time and the track position of rodal j's coupling."""
    if t is None:
        return ""
    s0 = getattr(system, "s0", None)
    pos = (f", s = {float(s0[j]) + system.speed * t:.1f} m" if s0 is not None
           and len(s0) > j else "")
    return f" at t = {t:.3f} s{pos}"


def _check_validity(system, diag_w, ev, t):
    """Lift-off, ΔQ/Q and Prud'homme ΣY events: (kind, message) or None."""
    Q, Y, N = diag_w[:, :, 0], diag_w[:, :, 1], diag_w[:, :, 2]
    side = ("left", "right")
    model = getattr(system, "model", None)
    q0 = 0.5 * model.axle_loads if model is not None else None
    if ev.lift_off:
        off = ~((Q > 0.0) & (N > 0.0))
        if off.any():
            j, w = (int(i) for i in np.argwhere(off)[0])
            dq = f" (ΔQ/Q = {(q0[j] - Q[j, w]) / q0[j]:.2f})" if q0 is not None else ""
            return "lift_off", (f"wheel lift-off: rodal {j + 1} {side[w]} wheel, vertical "
                                f"force Q = {Q[j, w]:.4g} N, normal force N = {N[j, w]:.4g} N"
                                f"{dq}{_where(system, j, t)}; the rigid-contact model is no "
                                "longer valid")
    if ev.delta_q_limit is not None and q0 is not None:
        dq = (q0[:, None] - Q) / q0[:, None]
        if (dq >= ev.delta_q_limit).any():
            j, w = np.unravel_index(int(np.argmax(dq)), dq.shape)
            return "delta_q", (f"ΔQ/Q = {dq[j, w]:.3f} of rodal {j + 1} {side[w]} wheel at or "
                               f"above the limit {ev.delta_q_limit:g}{_where(system, j, t)}")
    if ev.prudhomme and model is not None:
        sum_y = np.abs(Y[:, 0] - Y[:, 1])
        lim = 10e3 + model.axle_loads / 3.0
        ratio = sum_y / lim
        if (ratio > 1.0).any():
            j = int(np.argmax(ratio))
            return "prudhomme", (f"Prud'homme: |ΣY| = {sum_y[j] / 1e3:.2f} kN of rodal {j + 1} "
                                 f"above its limit 10 kN + P/3 = {lim[j] / 1e3:.2f} kN"
                                 f"{_where(system, j, t)}")
    return None


def _check_events(system, x, diag_w, diag_r, ev, state, dt, t=None):
    """Return a stop reason (kind, message) or None; ``state`` carries the Nadal exceedance
    timers and the wheels' Nadal limit, computed once. ``t`` [s] places the messages."""
    lim = state.get("nadal_limit")
    if lim is None:
        lim = state["nadal_limit"] = float(nadal_limit(system.nadal_angle, system.friction))
        table = (float(system.table.u[-1]) if ev.table_range and system.table is not None
                 else math.inf)
        state["table_limit"] = table
    code, j, w = _scan_events(x, diag_w, diag_r, state["table_limit"], ev.divergence_limit,
                              lim, state["nadal"], dt,
                              -1.0 if ev.nadal_duration is None else ev.nadal_duration)
    if code == 1:
        return "divergence", ("the state is not finite"
                              + (f" at t = {t:.3f} s" if t is not None else ""))
    if code in (0, 4):       # a wheel off its rail is the true reason, not its Y/Q
        stop = _check_validity(system, diag_w, ev, t)
        if stop:
            return stop
    if code == 0:
        return None
    uc = diag_r[j, 4]
    if code == 2:
        return "table_range", (f"rodal {j + 1}: lateral displacement {uc * 1e3:.2f} mm "
                               f"beyond the contact table (±{state['table_limit'] * 1e3:.1f} mm)"
                               + _where(system, j, t))
    if code == 3:
        return "divergence", (f"rodal {j + 1}: lateral displacement {uc * 1e3:.1f} mm above "
                              f"the divergence limit {ev.divergence_limit * 1e3:.1f} mm"
                              + _where(system, j, t))
    return "nadal", (f"rodal {j + 1} {'left' if w == 0 else 'right'} wheel: Y/Q above "
                     f"the Nadal limit for more than {ev.nadal_duration:g} s"
                     + _where(system, j, t))


def _stop(system, x, diag_w, diag_r, ev, state, dt, t):
    """The stop events the system declares (``system.stop_events``: objects with ``name``
    and ``check(system, x, wheel, body, events, state, dt, t) -> (kind, message) | None``),
    checked in order; a system that declares none gets :func:`_check_events`."""
    declared = getattr(system, "stop_events", None)
    if declared is None:
        return _check_events(system, x, diag_w, diag_r, ev, state, dt, t=t)
    for event in declared:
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
