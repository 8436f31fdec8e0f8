"""Track irregularities and kinks on the topology kernel: against the Talgo kernel (the
reference) on the 5-car Talgo set of examples/talgo_like_5.toml built as a topology, and the
physical checks of a bogie car (examples/cooperrider_car.toml) over irregular track."""

import sys
from pathlib import Path

import numpy as np
import pytest

from raildyn.model.builders.talgo import assemble_talgo
from raildyn.simulation import NonlinearSystem, simulate
from raildyn.simulation.topology_system import TopologySystem
from raildyn.track.irregularities import Irregularities
from raildyn.track.spec import parse_track

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_topology_kernel_vs_talgo import train as talgo_5  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
S = np.arange(0.0, 1000.0 + 0.25, 0.25)
Z = np.zeros_like(S)


def train(restrained=True):
    """The 5-car set of the kernels' cross-check, restrained at both ends by default."""
    return talgo_5(restrained)


def straight(kink=None):
    raw = {"name": "straight", "gauge": 1.435, "contact_distance": 1.5, "friction": 0.3,
           "rails": {"profile": "UIC60", "inclination": "1/40"},
           "segments": [{"type": "straight", "length": 2000.0}]}
    if kink is not None:
        raw["perturbation"] = {"kind": "kink", "amplitude": 0.004, "position": kink,
                               "length": 20.0}
    return parse_track(raw)


def broadband(seed=1):
    """All four channels, each a sum of 30 random-phase harmonics (wavelengths 3–60 m,
    amplitude ∝ λ: about 1 mm r.m.s. on alignment and level, 0.5 mm cross level, 0.3 mm
    gauge)."""
    rng = np.random.default_rng(seed)

    def channel(scale):
        lam = np.geomspace(3.0, 60.0, 30)
        ph = rng.uniform(0.0, 2.0 * np.pi, lam.size)
        return np.sum(scale * lam[:, None] / 60.0
                      * np.sin(2 * np.pi * S[None, :] / lam[:, None] + ph[:, None]), axis=0)
    return Irregularities(S, channel(1e-3), channel(1e-3), channel(5e-4), channel(3e-4),
                          "broadband")


def harmonic():
    """Alignment 0.5 mm at λ = 25 m, level 0.5 mm at 17 m, cross level 0.3 mm at 31 m."""
    return Irregularities(S, 0.5e-3 * np.sin(2 * np.pi * S / 25.0),
                          0.5e-3 * np.sin(2 * np.pi * S / 17.0),
                          0.3e-3 * np.sin(2 * np.pi * S / 31.0), Z, "harmonic")


@pytest.mark.parametrize("contact", ["table", "joly"])
@pytest.mark.parametrize("case", ["irregularities", "kink", "both"])
def test_same_right_hand_side_over_irregularities_and_a_kink(contact, case):
    """The restrained 5-car set (its end restraints anchored to the track follow the
    alignment) on straight track with irregularities on all four channels, a 4 mm kink under
    its middle, or both: at random small states (mm, cm/s; the bodies sunk by their static
    deflection) and times, both kernels give the same ẋ, static residual and wheel forces
    to 1e-12 of their largest entries (measured 1.5e-15): each wheel read at its own rail,
    the rails' heights and rates, the air springs' roll with the cant (``roll = "track"``),
    the restraints' anchors on the alignment. The inputs change ẋ by 4–45 % of its largest
    entry at these states (measured; so the comparison is not that of two perfect tracks)."""
    tr = train()
    irr = broadband() if case != "kink" else None
    track = straight(kink=30.0 if case != "irregularities" else None)
    ref = NonlinearSystem(tr, track, 40.0, contact=contact, irregularities=irr)
    top = TopologySystem(assemble_talgo(tr), track, 40.0, contact=contact,
                         irregularities=irr)
    flat = TopologySystem(assemble_talgo(tr), straight(), 40.0, contact=contact)
    assert top.has_irregularities == (irr is not None)
    assert top.data.has_kink == (case != "irregularities")
    rng = np.random.default_rng(7)
    n = tr.n_rodales
    for t in (0.0, 0.4, 0.9):
        q = rng.normal(scale=1e-3, size=ref.ndof)
        v = rng.normal(scale=1e-2, size=ref.ndof)
        q[ref.coords.z(0):ref.coords.z(0) + n] -= 0.01
        fr = ref.unpack(ref.fun(t, ref.pack(q, v)))
        ft = top.unpack(top.fun(t, top.pack(q, v)))
        np.testing.assert_array_equal(fr[0], ft[0])
        scale = np.max(np.abs(fr[1]))
        assert np.max(np.abs(fr[1] - ft[1])) < 1e-12 * scale
        change = np.max(np.abs(flat.unpack(flat.fun(t, top.pack(q, v)))[1] - ft[1]))
        assert change > 0.02 * scale
        qs = np.zeros(ref.ndof + ref.n_internal)
        qs[:ref.ndof] = q
        a, b = ref.static_residual(t, qs), top.static_residual(t, qs)
        assert np.max(np.abs(a - b)) < 1e-12 * np.max(np.abs(a))
        wa, wb = ref.diagnostics(t, ref.pack(q, v))[1], top.diagnostics(t, top.pack(q, v))[1]
        assert np.max(np.abs(wa - wb)) < 1e-12 * np.max(np.abs(wa))


def test_coloured_jacobian_over_irregularities_and_a_kink():
    """The kernel's coloured forward-difference Jacobian (its contact bodies' forces reused
    where a colour leaves their inputs unchanged) at a perturbed state over irregularities
    and a kink equals central differences of the right-hand side (h = 1e-7) within its band,
    to 1e-5 of the largest entry (measured 2e-7; Joly's geometry, smooth: on the table, whose
    smoothed contact jumps the rails bring within reach, central differences with h = 1e-7
    and 1e-8 differ by 5 % themselves)."""
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
    from test_topology_kernel import central_jacobian

    from raildyn.simulation import static_equilibrium
    model = assemble_talgo(train())
    top = TopologySystem(model, straight(kink=30.0), 40.0, contact="joly",
                         irregularities=broadband())
    x = static_equilibrium(TopologySystem(model, straight(), 40.0, contact="joly"), 0.0)
    x = x + 1e-4 * np.random.default_rng(2).standard_normal(x.size)
    Jc = central_jacobian(top, 0.4, x)
    J = np.full_like(Jc, np.nan)
    top.jac(0.4, x, None, J)
    n = x.size
    band = np.abs(np.subtract.outer(np.arange(n), np.arange(n))) <= top.half_band
    assert np.max(np.abs(J - Jc)[band]) < 1e-5 * np.max(np.abs(Jc))


def _runs(track, irr, **kw):
    tr = train()
    kw = dict(speed=40.0, t_end=2.5, output_rate=50.0, irregularities=irr,
              irregularity_fade_in=10.0, **kw)
    a = simulate(tr, track, **kw)
    b = simulate(assemble_talgo(tr), track, **kw)
    assert a.status == b.status == "completed", (a.message, b.message)
    return a.dataset, b.dataset


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.mark.parametrize("case", ["irregularities", "kink"])
def test_same_response_over_irregularities_and_a_kink(case):
    """2.5 s at 40 m/s of the restrained 5-car set through `simulate` on each kernel: over
    the harmonic irregularities (faded in over 10 m), or over a 4 mm kink 80–100 m (the
    leading running gears cross it at 0.4–0.9 s). Same rails under the running gears
    (bit-identical), and the r.m.s. of the running gears' lateral displacement (relative to
    the rails too), of the wheels' lateral and vertical forces and of the carbody sensors'
    lateral and vertical accelerations agree within 0.5 %: the two runs differ by the
    integration error only (CVODE at rtol 1e-6 and the irregular-track atol; the two
    kernels' Jacobians differ), measured 0.002–0.2 % on the irregularities (instantaneously
    up to 14 µm of 0.27 mm r.m.s. in u; at rtol 1e-9, atol 1e-11 the runs agree to
    4e-11 m)."""
    if case == "irregularities":
        a, b = _runs(straight(), harmonic())
        np.testing.assert_array_equal(a["rail_position"].values, b["rail_position"].values)
    else:
        a, b = _runs(straight(kink=80.0), None)
        assert "rail_position" not in b
        assert np.max(np.abs(a["rodal_lateral_displacement_to_rail"].values)) > 1e-3
    for var in ("rodal_lateral_displacement", "rodal_lateral_displacement_to_rail",
                "lateral_force", "vertical_force"):
        assert _rms(b[var].values) == pytest.approx(_rms(a[var].values), rel=5e-3), var
    for axis in range(2):
        sa = a["sensor_acceleration"].values[..., axis]
        sb = b["sensor_acceleration"].values[..., axis]
        assert sa.shape == sb.shape
        assert _rms(sb) == pytest.approx(_rms(sa), rel=5e-3), axis
    # the inputs moved the set: 0.2 mm r.m.s. or more (of 0.5 mm rails), 4 mm kink
    assert _rms(a["rodal_lateral_displacement"].values) > 1e-4


COOPERRIDER = EXAMPLES / "cooperrider_car.toml"


def _cooperrider(irr, **kw):
    kw = dict(speed=30.0, t_end=2.0, output_rate=50.0, irregularity_fade_in=10.0, **kw)
    sim = simulate(COOPERRIDER, straight(), irregularities=irr, **kw)
    assert sim.status == "completed", sim.message
    return sim.dataset


def test_consist_zero_irregularities_give_the_perfect_track_run():
    """The Cooperrider car (a bogie car on the topology kernel) 2 s at 30 m/s: all-zero
    irregularities give a run bit-identical to the run without (the kernel's perfect-track
    path), with the carbody sensors recorded."""
    a = _cooperrider(None)
    b = _cooperrider(Irregularities(S, Z, Z, Z, Z, "zero"))
    assert "sensor_acceleration" in a and "rail_position" not in b
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, name)


def test_consist_lateral_response_is_linear_and_vertical_quadratic_in_an_alignment():
    """The Cooperrider car 2 s at 30 m/s over a harmonic alignment (λ = 20 m, f = 1.5 Hz) of
    A = 0.1 mm and 0.2 mm, faded in over 10 m, on Joly's geometry with Kalker's linear law
    (the linear model's contact; CVODE at rtol 1e-9, atol 1e-12 so that the integration error
    does not blur the comparison). The lateral response is linear in A: the wheelsets'
    lateral displacement and the carbody sensors' lateral acceleration double with A
    (‖r(2A) − 2 r(A)‖ within 1e-5 of ‖2 r(A)‖, measured 5e-7), the lateral wheel forces
    within 1 % (measured 0.14 %: they carry the products of the normal forces with the
    contact angle); the vertical response is quadratic in A (the symmetric car moves
    vertically only through the lift ½ w_uu u² of the contact geometry): the sensors'
    vertical acceleration quadruples within 1e-4 (measured 3e-7). A perfect track leaves
    the car at rest (1e-9 of the response). With the tabulated S1002/UIC60 1:40 contact the
    response at these amplitudes is not linear (its contact jumps near the centred
    position, smoothed over 0.1 mm: 67 % off between 0.1 and 0.2 mm, measured)."""
    lam = 20.0
    kw = dict(contact="joly", rtol=1e-9, atol=1e-12)

    def alignment(amp):
        return Irregularities(S, amp * np.sin(2 * np.pi * S / lam), Z, Z, Z, "harmonic")
    flat = _cooperrider(None, **kw)
    one = _cooperrider(alignment(1e-4), **kw)
    two = _cooperrider(alignment(2e-4), **kw)
    for var, sel, power, tol in (("rodal_lateral_displacement", (), 1, 1e-5),
                                 ("sensor_acceleration", (Ellipsis, 0), 1, 1e-5),
                                 ("lateral_force", (), 1, 1e-2),
                                 ("sensor_acceleration", (Ellipsis, 1), 2, 1e-4)):
        base = flat[var].values[sel]
        r1 = one[var].values[sel] - base
        r2 = two[var].values[sel] - base
        size = np.linalg.norm(2 ** power * r1)
        assert size > 0.0
        if power == 1:
            assert np.linalg.norm(base - base[0]) < 1e-9 * size, var
        assert np.linalg.norm(r2 - 2 ** power * r1) < tol * size, (
            var, np.linalg.norm(r2 - 2 ** power * r1) / size)
    # a forced response of the order of the rails' 0.1 mm (measured 0.44 mm in the last
    # second: λ = 20 m is near the bogies' kinematic wavelength)
    u = one["rodal_lateral_displacement"].values
    assert 2e-5 < np.max(np.abs(u[-50:])) < 1e-3


def _models():
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
    from test_topology_kernel import bogie_car, jakobs_pair

    from raildyn.model.builders.consist import assemble_consist
    from raildyn.spec.vehicles import load
    return {"talgo": lambda: assemble_talgo(train()), "bogie car": bogie_car,
            "jakobs": jakobs_pair, "cooperrider": lambda: assemble_consist(load(COOPERRIDER))}


@pytest.mark.parametrize("which", ["talgo", "bogie car", "jakobs", "cooperrider"])
def test_input_linearisation_is_the_linear_models_track_input_maps(which):
    """With Joly's geometry and Kalker's linear law, the derivative of the kernel's ẋ at the
    static equilibrium with respect to the amplitude a of an irregularity (central
    differences, a = ±1e-6 m) is the linear model's input response
    −M⁻¹ (Kr r + Dr ṙ + Mr r̈) and Sr0 r + Sr1 ṙ (:func:`raildyn.linear.statespace.
    input_matrices`, r, ṙ, r̈ at every station's own distance): for each channel (alignment,
    level, cross level) constant, linear and quadratic in s (r, slope and curvature).
    The restrained Talgo set (air springs rolling with the cant, restraints to the
    alignment), a bogie car and a Jakobs unit built with the topology API, and the
    Cooperrider consist: within 1e-9 of the largest entry (measured 1e-10), except for an
    alignment with a slope: 3e-4 (measured 8e-6 – 1.9e-4), the contact bodies' yaw rows
    differing by W w_ψψ y_a′ — the nonlinear kernels' Joly lift ½ w_ψψ ψ² takes the yaw
    from the design track (the rails' yaw does not enter the contact, as in the Talgo kernel:
    raildyn.simulation.nonlinear._rail_constraint), the linear model's the yaw relative to
    the rails (raildyn.model.track_inputs.contact_inputs)."""
    from raildyn.linear.statespace import input_matrices
    from raildyn.simulation import static_equilibrium
    model = _models()[which]()
    V = 30.0
    track = straight()
    base = TopologySystem(model, track, V, contact="joly")
    x0 = static_equilibrium(base, 0.0)
    mats = input_matrices(model, V)
    M = np.asarray(model.M, float)
    n_st = model.reduction.topology.n_stations
    s_st = base.data.st_x[:n_st]                  # the stations' distances at t = 0
    shapes = {"constant": (lambda s: 1.0 + 0 * s, lambda s: 0 * s, lambda s: 0 * s),
              "linear": (lambda s: s / 100.0, lambda s: 0 * s + 0.01, lambda s: 0 * s),
              "quadratic": (lambda s: (s / 100.0) ** 2, lambda s: 2e-4 * s,
                            lambda s: 0 * s + 2e-4)}
    a = 1e-6
    for shape, (f, f1, f2) in shapes.items():
        for ch in range(3):
            out = []
            for sign in (1.0, -1.0):
                chans = [Z, Z, Z, Z]
                chans[ch] = sign * a * f(S)
                system = TopologySystem(model, track, V, contact="joly",
                                        irregularities=Irregularities(S, *chans, shape))
                out.append(system.fun(0.0, x0))
            _, dacc, dsdot = base.unpack((out[0] - out[1]) / (2 * a))
            r, rd, rdd = (np.zeros(3 * n_st) for _ in range(3))
            r[ch::3], rd[ch::3], rdd[ch::3] = f(s_st), V * f1(s_st), V * V * f2(s_st)
            lin = -np.linalg.solve(M, mats["Kr"] @ r + mats["Dr"] @ rd + mats["Mr"] @ rdd)
            scale = np.max(np.abs(lin))
            assert scale > 1.0                      # the input moves the model
            tol = 3e-4 if (ch == 0 and shape != "constant") else 1e-9
            assert np.max(np.abs(dacc - lin)) < tol * scale, (shape, ch)
            np.testing.assert_allclose(dsdot, mats["Sr0"] @ r + mats["Sr1"] @ rd,
                                       rtol=0, atol=1e-9 * scale)
