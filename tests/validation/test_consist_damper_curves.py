"""A consist's yaw and lateral dampers with a force–velocity curve or a blow-off
(``[secondary_types.*.yaw_dampers]`` / ``lateral_damper``, docs/vehicles.md).

The linear model takes the curve's first slope (``damping``), so its matrices do not move;
the topology kernel's ``series_damper`` law reads the stroke rate from the force through the
curve (or the two-segment blow-off characteristic), the same law functions the Talgo kernel's
inter-car dampers use (``raildyn.model.laws``)."""

from pathlib import Path

import numpy as np
import pytest

from raildyn.errors import InputError
from raildyn.model.assembly import assemble
from raildyn.model.kinds.series import blow_off_velocity
from raildyn.model.laws import damper_curve_velocity
from raildyn.simulation.topology_system import TopologySystem
from raildyn.spec.vehicles import load
from raildyn.track.spec import parse_track

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "talgo_like_13_power_heads.toml"
YAW = "secondary_types.flexicoil.yaw_dampers"
LAT = "secondary_types.flexicoil.lateral_damper"
C_YAW, C_LAT = 2.5e5, 3.0e4                  # the example's slopes [N s/m]
KS_YAW, KS_LAT = 1.0e7, 6.0e6                # and series stiffnesses [N/m]
KNEE = 0.1                                  # m/s: the yaw curve's slope falls to 30 % beyond
CURVE = {f"{YAW}.velocities": [0.0, KNEE, 0.4],
         f"{YAW}.forces": [0.0, C_YAW * KNEE, C_YAW * KNEE + 0.3 * C_YAW * 0.3]}
BLOW = {f"{LAT}.blow_off_force": 4.0e3, f"{LAT}.blow_off_damping": 0.25 * C_LAT}


def _straight():
    return parse_track({"name": "straight", "gauge": 1.435, "contact_distance": 1.5,
                        "friction": 0.3, "rails": {"profile": "UIC60", "inclination": "1/40"},
                        "segments": [{"type": "straight", "length": 2000.0}]})


def test_curves_and_blow_off_leave_the_linear_model_and_act_in_the_kernel():
    """Power cars' yaw dampers with a curve (knee at 0.1 m/s, 30 % slope beyond) and lateral
    dampers with a blow-off at 4 kN: the linear matrices are the plain consist's exactly; at
    zero coordinates with every damper stroke σ set so that its force k_s (0 − σ) is 3× the
    yaw curve's knee force, the kernel's stroke rates of exactly the 8 yaw and 4 lateral
    dampers of the two power cars change, each to the curve's (or the blow-off's) inverse at
    its force (1e-12); every other internal state's rate is the plain consist's."""
    plain, shaped = load(EXAMPLE), load(EXAMPLE, {**CURVE, **BLOW})
    m0, m1 = assemble(plain), assemble(shaped)
    for name in ("M", "K", "D0", "D1", "G"):
        a, b = getattr(m0, name), getattr(m1, name)
        if a is not None:
            np.testing.assert_array_equal(a, b)
    track = _straight()
    s0 = TopologySystem(m0, track, 50.0, contact="joly")
    s1 = TopologySystem(m1, track, 50.0, contact="joly")
    assert s0.n_internal == s1.n_internal >= 12
    rng = np.random.default_rng(3)
    q = np.zeros(len(s0.reduction.names))
    # |σ| such that the yaw dampers' force k_s |σ| is 3 knees
    sigma = 3.0 * C_YAW * KNEE / KS_YAW * rng.choice([-1.0, 1.0], size=s0.n_internal)
    r0 = s0.unpack(s0.fun(0.0, s0.pack(q, q, sigma)))[2]
    r1 = s1.unpack(s1.fun(0.0, s1.pack(q, q, sigma)))[2]
    changed = np.abs(r1 - r0) > 1e-9 * np.abs(r0).max()
    yaw = np.isclose(np.abs(r0), 3.0 * KNEE, rtol=1e-12)       # F / c_yaw = 3 knees
    lat = np.isclose(np.abs(r0), KS_LAT * np.abs(sigma) / C_LAT, rtol=1e-12)
    assert yaw.sum() == 8 and lat.sum() == 4
    np.testing.assert_array_equal(changed, yaw | lat)
    v, f = (np.asarray(CURVE[f"{YAW}.{k}"], float) for k in ("velocities", "forces"))
    for i in np.flatnonzero(yaw):
        force = C_YAW * r0[i]
        assert r1[i] == pytest.approx(damper_curve_velocity(force, v, f), rel=1e-12)
        assert abs(r1[i]) > abs(r0[i])           # softer beyond the knee: a faster stroke
    for i in np.flatnonzero(lat):
        force = C_LAT * r0[i]
        expected = blow_off_velocity(force, C_LAT, BLOW[f"{LAT}.blow_off_force"],
                                     BLOW[f"{LAT}.blow_off_damping"])
        assert r1[i] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("overrides, field", [
    ({f"{YAW}.velocities": [0.0, 0.1], f"{YAW}.forces": [0.0, 2.0e4]}, f"{YAW}.damping"),
    ({f"{YAW}.velocities": [0.0, 0.1]}, f"{YAW}.forces"),
    ({**CURVE, f"{YAW}.blow_off_force": 1.0e4, f"{YAW}.blow_off_damping": 1.0e4},
     f"{YAW}.blow_off_force"),
    ({**CURVE, f"{YAW}.series_stiffness": 0.0}, f"{YAW}.series_stiffness"),
    ({f"{LAT}.blow_off_force": 4.0e3}, f"{LAT}.blow_off_damping"),
    ({f"{YAW}.velocities": [0.0, 0.1, 0.2],
      f"{YAW}.forces": [0.0, C_YAW * 0.1, C_YAW * 0.1]}, f"{YAW}.forces"),
])
def test_bad_damper_curves_name_their_field(overrides, field):
    with pytest.raises(InputError) as err:
        load(EXAMPLE, overrides)
    assert err.value.path == field
