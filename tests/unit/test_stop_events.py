"""Stop events that name the true reason a run leaves the model's validity (issue
"hardening"): wheel lift-off, ΔQ/Q and Prud'homme ΣY exceedance, with quantity, place and
time — checked on the event logic with hand-made contact diagnostics."""

from types import SimpleNamespace

import numpy as np
import pytest

from raildyn.errors import InputError
from raildyn.simulation.events import Events
from raildyn.simulation.events import contact_checks as _check_events

N_RODALES = 4
AXLE = np.array([100e3, 120e3, 120e3, 100e3])            # static axle loads P [N]


def _system():
    """What the event check reads of a NonlinearSystem: axle loads, coupling positions s0 [m]
    at t = 0, speed [m/s], the Nadal angle and friction, no contact table."""
    return SimpleNamespace(model=SimpleNamespace(axle_loads=AXLE), s0=np.array([0., 13., 26.,
                                                                                 39.]),
                           speed=50.0, nadal_angle=np.radians(70.0), friction=0.3, table=None)


def _diag(Q=None, Y=None, N=None):
    w = np.zeros((N_RODALES, 2, 12))
    w[:, :, 0] = 0.5 * AXLE[:, None] if Q is None else Q
    w[:, :, 1] = 0.0 if Y is None else Y
    w[:, :, 2] = w[:, :, 0] if N is None else N
    return w, np.zeros((N_RODALES, 5))


def _check(events, **diag):
    w, r = _diag(**diag)
    return _check_events(_system(), np.zeros(3), w, r, Events.from_any(events),
                         {"nadal": np.zeros((N_RODALES, 2))}, 0.01, t=2.0)


def test_nothing_to_report_at_static_loads():
    assert _check({"delta_q_limit": 0.6, "prudhomme": True}) is None


def test_wheel_lift_off_stops_with_the_true_reason():
    """Q ≤ 0 on rodal 3's right wheel: lift-off (ΔQ/Q = 1.05), not "Y/Q above Nadal" — even
    with an immediate Nadal event."""
    Q = 0.5 * AXLE[:, None].repeat(2, 1)
    Q[2, 1] = -3e3
    kind, msg = _check({"nadal_duration": 0.0}, Q=Q)
    assert kind == "lift_off"
    assert msg.startswith("wheel lift-off: rodal 3 right wheel, vertical force Q = -3000 N")
    assert "(ΔQ/Q = 1.05)" in msg and "at t = 2.000 s, s = 126.0 m" in msg   # 26 + 50·2
    N = Q.copy()
    N[2, 1], Q[2, 1] = 0.0, 1e3                    # normal force gone, Q still positive
    assert _check({}, Q=Q, N=N)[0] == "lift_off"
    assert _check({"lift_off": False, "nadal_duration": None}, Q=Q, N=N) is None


def test_delta_q_over_q_exceedance_is_optional():
    Q = 0.5 * AXLE[:, None].repeat(2, 1)
    Q[1, 0] *= 0.35                                 # ΔQ/Q = 0.65 on rodal 2 left
    assert _check({}, Q=Q) is None
    kind, msg = _check({"delta_q_limit": 0.6}, Q=Q)
    assert kind == "delta_q"
    assert msg == ("ΔQ/Q = 0.650 of rodal 2 left wheel at or above the limit 0.6 at t = 2.000 s,"
                   " s = 113.0 m")
    with pytest.raises(InputError, match="events.delta_q_limit"):
        Events.from_any({"delta_q_limit": 1.5})


def test_prudhomme_sum_y_exceedance_is_optional():
    """ΣY = Y_left − Y_right of rodal 4 = 45 kN > 10 kN + 100 kN/3 = 43.33 kN."""
    Y = np.zeros((N_RODALES, 2))
    Y[3] = (25e3, -20e3)
    Y[1] = (20e3, -20e3)                            # 40 kN < 50 kN: within its limit
    assert _check({}, Y=Y) is None
    kind, msg = _check({"prudhomme": True}, Y=Y)
    assert kind == "prudhomme"
    assert msg == ("Prud'homme: |ΣY| = 45.00 kN of rodal 4 above its limit 10 kN + P/3 = "
                   "43.33 kN at t = 2.000 s, s = 139.0 m")
