"""Nonlinear critical speed of a consist (the topology kernel): the Cooperrider car of
examples/cooperrider_car.toml (DYTSI's parameters, G and μ = 0.15; raildyn's S1002/UIC60 1:40
table) on straight track, by both methods (docs/findings.md, "Cooperrider car"). Short
versions of the runs there: a ramp over 56 → 44 m/s and a bifurcation diagram at two speeds."""

from pathlib import Path

import numpy as np
import pytest

from raildyn.nonlinear_stability import bifurcation_diagram, ramp_critical_speed
from raildyn.spec.vehicles import load

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def car():
    return load(EXAMPLES / "cooperrider_car.toml")


def test_ramp_and_bifurcation_agree_on_where_the_hunting_cycle_is_lost(car):
    """The flange-bounded hunting cycle (≈ 2.4–3.3 mm) exists at 55 m/s from the large (6 mm)
    disturbance, while the small one (0.5 mm) stays on a sub-millimetre oscillation: two
    coexisting states (hysteresis). At 45 m/s the large disturbance no longer keeps it
    (< 0.6 mm, the small-amplitude oscillation of raildyn's table near the centre). The ramp
    from 56 m/s at 1 m/s² loses it between those speeds (the full runs of docs/findings.md:
    the bifurcation grid keeps it at 50, not at 45 m/s): far below the linear critical speed 108.4 m/s (the linear
    model on DYTSI's table's centred conicity 0.029, against 0.37 at 1 mm on raildyn's)."""
    bif = bifurcation_diagram(car, [45.0, 55.0], t_end=8.0, window=2.0, workers=1)
    small, large = bif.amplitude[:, 0], bif.amplitude[:, 1]
    assert 2.0e-3 < large[1] < 4.0e-3 and bool(bif.sustained[1, 1])
    assert small[1] < 1.0e-3
    assert large[0] < 0.6e-3
    assert bif.linear_critical_speed == pytest.approx(108.4, abs=0.1)
    # threshold 1 mm: between the hunting cycle (> 2 mm) and the small oscillation near the
    # centre (< 0.6 mm at every speed of the full diagram), which the default 20 % of the
    # settled envelope may not clear
    ramp = ramp_critical_speed(car, 56.0, 44.0, deceleration=1.0, speed_step=1.0,
                               threshold=1e-3)
    assert ramp.status == "completed", ramp.message
    assert ramp.nonlinear_critical_speed is not None
    assert 45.0 < ramp.nonlinear_critical_speed < 55.0
    # at the start of the ramp the cycle is the flange-bounded one of the bifurcation run
    settled = ramp.envelope[np.searchsorted(ramp.t, 2.0)]
    assert settled == pytest.approx(large[1], rel=0.3)
