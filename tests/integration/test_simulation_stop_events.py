"""A run whose wheels leave the rails stops on lift-off with the true reason (issue
"hardening"), and the optional ΔQ/Q event stops at its threshold; the recorded outputs agree
with the stop message."""

import pytest

from raildyn.simulation import NonlinearSystem, simulate, static_equilibrium
from raildyn.spec.train import load
from raildyn.track.spec import load_track

from ..conftest import EXAMPLES


@pytest.fixture(scope="module")
def kicked():
    """The 5-car set at 30 m/s on the straight start of the R1500 circuit, from its static
    equilibrium with every coupling given an upward velocity ``kick`` [m/s]."""
    train = load(EXAMPLES / "talgo_like_5.toml")
    track = load_track(EXAMPLES / "curve_R1500.toml")
    system = NonlinearSystem(train, track, 30.0)
    x0 = static_equilibrium(system, 0.0)

    def state(kick):
        q, v, s = system.unpack(x0)
        v = v.copy()
        for j in range(train.n_rodales):
            v[system.coords.z(j)] += kick
        return system.pack(q, v, s)
    return train, track, state


def test_wheel_lift_off_stops_the_run(kicked):
    train, track, state = kicked
    sim = simulate(train, track, speed=30.0, t_end=0.5, initial_state=state(2.0))
    assert sim.status == "lift_off", sim.message
    assert sim.message.startswith("wheel lift-off: rodal ")
    assert "ΔQ/Q = 1." in sim.message and " at t = " in sim.message and ", s = " in sim.message
    last = sim.dataset.isel(time=-1)
    # the outputs at the stop hold the unloaded wheel: ΔQ/Q >= 1 (Q <= 0) somewhere
    assert float(last["delta_q_over_q"].max()) >= 1.0
    assert float(sim.dataset["time"][-1]) < 0.5


def test_delta_q_event_stops_at_its_threshold(kicked):
    train, track, state = kicked
    sim = simulate(train, track, speed=30.0, t_end=0.5, initial_state=state(1.0),
                   events={"delta_q_limit": 0.4})
    assert sim.status == "delta_q", sim.message
    dq = sim.dataset["delta_q_over_q"]
    assert float(dq.isel(time=-1).max()) >= 0.4 > float(dq.isel(time=slice(0, -1)).max())
    # without the event the same run goes on (its ΔQ/Q peaks at ~0.52 and the wheels stay on)
    free = simulate(train, track, speed=30.0, t_end=0.5, initial_state=state(1.0))
    assert free.status == "completed"
    assert 0.4 < float(free.dataset["delta_q_over_q"].max()) < 1.0
