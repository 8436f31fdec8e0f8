"""Stop events of a nonlinear run: the options (:class:`Events`), what a system declares
(:class:`StopEvent`), and the wheel–rail contact checks every contact model shares.

A system declares its stop events (``system.stop_events``, a tuple of :class:`StopEvent`);
:func:`raildyn.simulation.integrate.integrate` checks them in order after every output point
(so their time resolution is the output interval). The contact checks
(:func:`contact_checks`, the :data:`CONTACT_CHECKS` event): ``table_range``, ``nadal``,
``divergence``, ``lift_off``, ``delta_q``, ``prudhomme`` — see the integrator's docstring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..contact.criteria import nadal_limit
from ..errors import InputError

__all__ = ["Events", "StopEvent", "contact_checks", "CONTACT_CHECKS"]


@dataclass(frozen=True)
class StopEvent:
    """A stop condition a system declares: ``check(system, x, wheel, body, events, state, dt,
    t)`` returns ``(kind, message)`` or None after every output point (``wheel``, ``body``:
    the per-wheel and per-running-gear diagnostics arrays at that point)."""

    name: str
    check: object
    doc: str = ""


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
                                 "a ratio ΔQ/Q in (0, 1], or none (no such stop)")
            if ev.nadal_duration is not None and not ev.nadal_duration >= 0:
                raise InputError("events.nadal_duration", f"got {ev.nadal_duration!r}; "
                                 "expected a duration >= 0 s, or none (no such stop)")
            if not ev.divergence_limit > 0:
                raise InputError("events.divergence_limit", f"got {ev.divergence_limit!r}; "
                                 "expected a displacement > 0 m")
            return ev
        raise InputError("events", f"got {events!r}; expected None, an Events or a dict")


@numba.njit(cache=True)
def _scan_events(x, diag_w, diag_r, table_limit, divergence_limit, nadal_lim, timer, dt,
                 nadal_duration):
    """Compiled core of :func:`contact_checks`: (code, rodal, wheel) with code 0 (none),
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


@numba.njit(cache=True)
def _any_validity_event(diag_w, axle_loads, lift_off, delta_q_limit, prudhomme):
    """Compiled test of :func:`_check_validity`'s conditions (same comparisons, a non-finite
    force counting as a lift-off): True if one of them holds, so that the messages are
    built only then. ``axle_loads`` empty: no model (ΔQ/Q and Prud'homme off);
    ``delta_q_limit`` NaN: ΔQ/Q off."""
    have = axle_loads.shape[0] > 0
    if have and axle_loads.shape[0] != diag_w.shape[0]:
        return True             # (let the full check say what does not match)
    for j in range(diag_w.shape[0]):
        for w in range(2):
            Q = diag_w[j, w, 0]
            if lift_off and not (Q > 0.0 and diag_w[j, w, 2] > 0.0):
                return True
            if have and not math.isnan(delta_q_limit):
                q0 = 0.5 * axle_loads[j]
                if (q0 - Q) / q0 >= delta_q_limit:
                    return True
        if have and prudhomme and \
                abs(diag_w[j, 0, 1] - diag_w[j, 1, 1]) / (10e3 + axle_loads[j] / 3.0) > 1.0:
            return True
    return False


_NO_LOADS = np.zeros(0)


@numba.njit(cache=True)
def max_abs_at(b, idx):
    """max |b[idx]| (NaN if one of them is NaN, as ``np.max(np.abs(b[idx]))``; 0 for no
    index): one compiled call for a stop event's check at every output point."""
    m = 0.0
    for k in range(idx.shape[0]):
        a = abs(b[idx[k]])
        if math.isnan(a):
            return a
        m = max(m, a)
    return m


def _check_validity(system, diag_w, ev, t):
    """Lift-off, ΔQ/Q and Prud'homme ΣY events: (kind, message) or None."""
    model = getattr(system, "model", None)
    loads = (np.ascontiguousarray(model.axle_loads, dtype=float) if model is not None
             else _NO_LOADS)
    if not _any_validity_event(np.ascontiguousarray(diag_w), loads, bool(ev.lift_off),
                               math.nan if ev.delta_q_limit is None
                               else float(ev.delta_q_limit), bool(ev.prudhomme)):
        return None
    Q, Y, N = diag_w[:, :, 0], diag_w[:, :, 1], diag_w[:, :, 2]
    side = ("left", "right")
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


def contact_checks(system, x, diag_w, diag_r, ev, state, dt, t=None):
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



CONTACT_CHECKS = StopEvent(
    "contact", contact_checks,
    "table range, divergence, Nadal, lift-off, ΔQ/Q and Prud'homme checks of the running gears")
