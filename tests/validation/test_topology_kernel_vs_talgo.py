"""The topology kernel against the Talgo kernel (the reference): the 5-car Talgo set of
examples/talgo_like_5.toml built as a topology and run through
:class:`raildyn.simulation.topology_system.TopologySystem`, compared with
:class:`raildyn.simulation.NonlinearSystem` on the same train and track."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from raildyn.model.builders.talgo import assemble_talgo
from raildyn.simulation import NonlinearSystem, static_equilibrium
from raildyn.simulation.integrate import integrate
from raildyn.simulation.topology_system import TopologySystem
from raildyn.spec.train import parse
from raildyn.track.spec import load_track, parse_track

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def train(restrained=False):
    raw = tomllib.loads((EXAMPLES / "talgo_like_5.toml").read_text())
    if restrained:
        end = dict(condition="restrained", lateral_stiffness=2e6, lateral_damping=2e5,
                   yaw_stiffness=5e7, yaw_damping=1e6)
        raw["rear_end"], raw["front_end"] = dict(end), dict(end)
    return parse(raw)


def straight():
    return parse_track({"name": "straight", "gauge": 1.435, "contact_distance": 1.5,
                        "friction": 0.3, "rails": {"profile": "UIC60", "inclination": "1/40"},
                        "segments": [{"type": "straight", "length": 2000.0}]})


@pytest.mark.parametrize("contact", ["table", "joly"])
@pytest.mark.parametrize("restrained", [False, True])
def test_same_right_hand_side_on_straight_track(contact, restrained):
    """At random small states (mm, cm/s; the bodies sunk by their static deflection) both
    kernels give the same ẋ to 1e-10 relative: same coordinates, mass matrix, elements,
    rigid-contact functions, normal forces and creep forces (Shen–Hedrick–Elkins on the
    S1002/UIC60 table, or Kalker's linear law on Joly's geometry)."""
    tr = train(restrained)
    ref = NonlinearSystem(tr, straight(), 40.0, contact=contact)
    top = TopologySystem(assemble_talgo(tr), straight(), 40.0, contact=contact)
    assert top.n_states == ref.n_states and top.ndof == ref.ndof
    rng = np.random.default_rng(7)
    n = tr.n_rodales
    for _ in range(4):
        q = rng.normal(scale=1e-3, size=ref.ndof)
        v = rng.normal(scale=1e-2, size=ref.ndof)
        q[ref.coords.z(0):ref.coords.z(0) + n] -= 0.01
        fr = ref.unpack(ref.fun(0.0, ref.pack(q, v)))
        ft = top.unpack(top.fun(0.0, top.pack(q, v)))
        np.testing.assert_array_equal(fr[0], ft[0])            # q̇ = v
        assert np.max(np.abs(fr[1] - ft[1])) < 1e-10 * np.max(np.abs(fr[1]))


def test_same_quasi_static_curving_on_R1500():
    """A 6 s run at 50 m/s from the initial straight of examples/curve_R1500.toml into its
    arc (R = 1500 m, 150 mm cant; the whole set in the arc for the last 2 s), both ends
    restrained (the free-ended 5-car set is not steady there: its leading end diverges slowly,
    docs/findings.md). The two kernels measure the cars in different frames (couplings vs the
    car's centre: module docstring of raildyn.simulation.topology_kernel), so they agree to
    the model's first order, not to rounding. Over the last second: the mean rodal positions
    relative to the rails within 0.02 mm (of up to 6.2 mm, flange contact) and the mean yaw
    angles within 0.02 mrad; instantaneously within 0.1 mm / 0.1 mrad (the third rodal, between
    its flanges, still swings slowly by 0.3 mm there, so the two runs differ by a small phase);
    the wheels' vertical and lateral forces within 1 % of the static wheel load at every
    output point. (In the entry transition they differ by more, up to 1.8 mm: the Talgo
    kernel's guidance yaw offset there, test_guidance_yaw_on_a_transition_is_the_chord_
    geometry.)"""
    tr = train(restrained=True)
    track = load_track(EXAMPLES / "curve_R1500.toml")
    ref = NonlinearSystem(tr, track, 50.0, rear_position=120.0)
    top = TopologySystem(assemble_talgo(tr), track, 50.0, rear_position=120.0)
    runs = []
    for system, kw in ((ref, {}), (top, dict(backend="sksundae"))):
        r = integrate(system, static_equilibrium(system, 0.0), 6.0, output_rate=50.0, **kw)
        assert r["status"] == "completed", r["message"]
        runs.append(r)
    a, b = runs
    tail = slice(-51, None)                          # the last second, train in the arc
    assert np.all(a["rodal"][tail, :, 3] > 0.6)      # a_nc = 0.68 m/s²: it is curving
    assert np.max(np.abs(a["rodal"][tail, :, 4])) > 5e-3     # and flanging
    q0 = 0.5 * ref.model.axle_loads[None, :, None]
    for col in (4, 2):                               # u relative to the rails, yaw
        mean = np.abs(a["rodal"][tail, :, col].mean(0) - b["rodal"][tail, :, col].mean(0))
        assert np.max(mean) < 2e-5
        assert np.max(np.abs(a["rodal"][tail, :, col] - b["rodal"][tail, :, col])) < 1e-4
    for col in (0, 1):                               # Q, Y
        err = np.abs(a["wheel"][tail, :, :, col] - b["wheel"][tail, :, :, col]) / q0
        assert np.max(err) < 0.01


@pytest.mark.parametrize("which", ["bogie car", "jakobs"])
def test_bogie_vehicles_curving_balances_the_frame_loads(which):
    """A conventional car on two bogies and a Jakobs unit (two carbodies articulated above a
    shared bogie; tests/unit/test_topology_kernel.py::bogie_car, ::jakobs_pair, built with the
    topology API) run at 50 m/s for 9 s from the initial straight of
    examples/curve_R1500.toml into its arc (a_nc = V²/R cos αx − g sin αx = 0.68 m/s²; the
    whole vehicle in the arc for the last 5.5 s). At the end, quasi-static in the arc: the
    wheels' vertical forces sum to the bodies' load in the canted frame,
    Σ m (g cos αx + V²κ sin αx) (1.2 % above the weight), within 0.05 %; their lateral forces
    in the track plane (mean over the last second) to Σ m a_nc within 3 % (measured 0.4–1 %;
    the leading wheelsets are near their flanges, where the smoothed table's Γw′ and contact
    angle agree less well; the Talgo kernel shares this); the leading wheelset of each bogie
    runs outwards of the trailing one, both to the outer (right, u < 0) rail."""
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
    from test_topology_kernel import bogie_car, jakobs_pair
    model = bogie_car() if which == "bogie car" else jakobs_pair()
    track = load_track(EXAMPLES / "curve_R1500.toml")
    V = 50.0
    system = TopologySystem(model, track, V, rear_position=150.0)
    run = integrate(system, static_equilibrium(system, 0.0), 450.0 / V, output_rate=50.0,
                    backend="sksundae")
    assert run["status"] == "completed", run["message"]
    wheels, gears = run["wheel"][-1], run["rodal"][-1]
    mass = sum(b.mass for b in model.reduction.topology.bodies)
    cant = np.arcsin(0.150 / 1.5)
    vertical = mass * (9.81 * np.cos(cant) + V ** 2 / 1500.0 * np.sin(cant))
    assert wheels[:, :, 0].sum() == pytest.approx(vertical, rel=5e-4)
    a_nc = gears[0, 3]
    assert a_nc == pytest.approx(V ** 2 / 1500.0 * np.cos(cant) - 9.81 * np.sin(cant), rel=1e-6)
    last = run["wheel"][-50:]                        # the last second: trailing wheelsets
    lateral = (last[:, :, 1, 1] - last[:, :, 0, 1]).sum(axis=1).mean()    # still swing a little
    assert lateral == pytest.approx(mass * a_nc, rel=0.03)
    u = gears[:, 4]                                  # wheelsets rear to front
    assert np.all(u < 0) and np.all(u[1::2] < u[0::2])


def test_guidance_yaw_on_a_transition_is_the_chord_geometry():
    """Cars standing as exact chords of the R1500 entry clothoid (both ends of every car on
    the track centre line; κ′ = 1/(1500 · 120) 1/m²): the rodal yaw relative to the track is
    the bisector of the two chords, κ′a²/6 for an inner rodal and, with the end guidance
    ψ_1 = (3/2)β_1 − (1/2)β_2 (eq. 5.3-5.4), −κ′a²/3 at the ends (small-angle geometry:
    a chord's heading is the mean of the track heading over it). The topology kernel (each
    body in its own frame, the frames' offsets by Simpson's rule, exact on clothoids) gives
    them to 1e-6; the Talgo kernel's chord form of the offset ψ0 (eq. 5.28-5.29) gives ±κ′a²/4
    (0.08 mrad more on this clothoid, zero on arcs and straights; docs/findings.md)."""
    from scipy.integrate import quad

    from raildyn.track.alignment import angles_by_distance
    tr = train()
    track = load_track(EXAMPLES / "curve_R1500.toml")
    rear = 225.0                                     # the whole set on the clothoid 200-320 m
    top = TopologySystem(assemble_talgo(tr), track, 38.0, rear_position=rear, contact="joly")
    ref = NonlinearSystem(tr, track, 38.0, rear_position=rear, contact="joly")
    ka = top.alignment.kernel_arrays()

    def heading(s):
        return angles_by_distance(np.atleast_1d(float(s)), *ka)[2, 0]
    n, a = tr.n_rodales, tr.cars[0].length
    cars = [b.x for b in top.reduction.topology.bodies if b.kind == "car"]
    names = top.model.coordinate_names
    q = np.zeros(top.ndof)
    for j in range(n):            # y_j: car j's rear (the last car's front) in the car's frame
        s_c = rear + cars[min(j, n - 2)]
        q[names.index(f"y{j + 1}")] = quad(lambda s: heading(s) - heading(s_c), s_c,
                                           rear + j * a)[0]
    psi = top.diagnostics(0.0, top.pack(q, np.zeros_like(q)))[2][:, 2]
    kappa1 = 1.0 / (1500.0 * 120.0)
    exact = np.full(n, kappa1 * a * a / 6.0)
    exact[[0, -1]] = -kappa1 * a * a / 3.0
    np.testing.assert_allclose(psi, exact, rtol=1e-6)
    zero = np.zeros(ref.ndof)                        # the Talgo kernel's chords: y_j = 0
    psi_ref = ref.diagnostics(0.0, ref.pack(zero, zero))[2][:, 2]
    np.testing.assert_allclose(np.abs(psi_ref), kappa1 * a * a / 4.0, rtol=1e-3)


def internal_train(nishimura=True, curve=True):
    """The restrained 5-car set with Nishimura air springs ([nonlinear] air_spring_model; the
    data of tests/unit/test_nonlinear_model.py) and/or rigid-front inter-car dampers with a
    force–velocity curve that is not a straight line (three points, slope 2e5 N·s/m at 0)."""
    raw = tomllib.loads((EXAMPLES / "talgo_like_5.toml").read_text())
    end = dict(condition="restrained", lateral_stiffness=2e6, lateral_damping=2e5,
               yaw_stiffness=5e7, yaw_damping=1e6)
    raw["rear_end"], raw["front_end"] = dict(end), dict(end)
    if nishimura:
        for s in raw["suspensions"].values():
            s["nishimura"] = {"k1": 1e5, "k2": 4e5, "k3": 2e5, "c": 3e4}
        raw.setdefault("nonlinear", {})["air_spring_model"] = "nishimura"
    if curve:
        for ic in raw["intercar_types"].values():
            ic["yaw_stiffness"] = ic["yaw_damping"] = 0.0
            ic["longitudinal_dampers"] = {"series_stiffness": 5e6, "lateral_offset": 1.2,
                                          "velocities": [0.0, 0.1, 1.0],
                                          "forces": [0.0, 2e4, 5e4]}
    return parse(raw)


def state_map(top, ref, tr):
    """Index into the Talgo kernel's internal states and factor of each of the topology
    kernel's (Nishimura: the + and − spring's x_r of each rodal, the same; a longitudinal
    damper pair: the relative yaw its strokes take, stroke σ / d)."""
    from raildyn.model.kind_laws import LAW_STATES
    from raildyn.model.kinds import KINDS
    n = tr.n_rodales
    base_ld = 2 * n if tr.nonlinear.air_spring_model == "nishimura" else 0
    index, factor = [], []
    for conn, _ in top._elements:
        states = LAW_STATES[KINDS[conn.kind].law]
        if states:
            j = int(conn.name.split()[2 if conn.kind == "nishimura_air_springs" else -1]) - 1
        if conn.kind == "nishimura_air_springs":
            index += [2 * j, 2 * j + 1]
            factor += [1.0, 1.0]
        elif conn.kind == "rotational_series_damper":
            index.append(base_ld + j - 1)
            factor.append(1.0 / conn.params["lever_arm"])
        else:
            assert states == 0, conn.kind
    assert len(index) == top.n_internal == ref.n_internal
    return np.array(index), np.array(factor)


@pytest.mark.parametrize("nishimura, curve", [(True, False), (False, True), (True, True)],
                         ids=["nishimura", "damper curve", "both"])
def test_same_right_hand_side_with_nishimura_and_damper_curves(nishimura, curve):
    """Nishimura air springs and inter-car damper curves on both kernels (the topology
    kernel's laws nishimura_air_springs and series_damper with a table, raildyn.model.kinds):
    at random states (mm, cm/s; internal deflections 1 mm, strokes up to 1 cm so that the
    dampers' forces run beyond the curve's first point) the accelerations and the
    internal-state rates agree to 1e-12 relative (rounding: the two kernels sum the same
    terms in another order)."""
    tr = internal_train(nishimura, curve)
    ref = NonlinearSystem(tr, straight(), 40.0)
    top = TopologySystem(assemble_talgo(tr), straight(), 40.0)
    idx, fac = state_map(top, ref, tr)
    rng = np.random.default_rng(11)
    n = tr.n_rodales
    beyond = 0
    for _ in range(4):
        q = rng.normal(scale=1e-3, size=ref.ndof)
        v = rng.normal(scale=1e-2, size=ref.ndof)
        q[ref.coords.z(0):ref.coords.z(0) + n] -= 0.01
        s_ref = rng.normal(scale=1e-3, size=ref.n_internal)
        if curve:
            s_ref[2 * n if nishimura else 0:] *= 10.0
        s_top = s_ref[idx] * fac
        fr = ref.unpack(ref.fun(0.0, ref.pack(q, v, s_ref)))
        ft = top.unpack(top.fun(0.0, top.pack(q, v, s_top)))
        np.testing.assert_array_equal(fr[0], ft[0])
        assert np.max(np.abs(fr[1] - ft[1])) < 1e-12 * np.max(np.abs(fr[1]))
        sdot = fr[2][idx] * fac
        assert np.max(np.abs(sdot - ft[2])) < 1e-12 * np.max(np.abs(sdot))
        if curve:       # the dampers' forces reach beyond the curve's first segment
            d = tr.intercar.longitudinal_dampers
            beyond += np.sum(np.abs(fr[2][2 * n if nishimura else 0:]) > d.velocities[1])
    assert not curve or beyond > 0


def test_same_run_with_nishimura_and_damper_curves():
    """A 1.5 s run at 40 m/s on straight track from each kernel's static equilibrium (the two
    agree to 1e-9 m) with the middle rodal pushed 3 mm aside, Nishimura air springs and
    inter-car damper curves on: the rodales' lateral displacements and yaw angles agree within
    1e-5 m and 1e-5 rad at every output point (measured 2.9e-6 m: the integrators' error at
    their default rtol 1e-6 — same right-hand side, different state order and Jacobian
    pattern), the internal states — the Nishimura springs' branch deflections (0.1–0.2 m,
    moving by 0.1 mm) and the dampers' strokes over d (up to 1e-4 rad) — within 1e-6 m or rad
    (measured 2.7e-7, the same integrators' error), and the motion is not small (the rodal
    swings by > 1 mm)."""
    tr = internal_train()
    ref = NonlinearSystem(tr, straight(), 40.0)
    top = TopologySystem(assemble_talgo(tr), straight(), 40.0)
    idx, fac = state_map(top, ref, tr)
    x_ref, x_top = static_equilibrium(ref, 0.0), static_equilibrium(top, 0.0)
    (qr, _, sr), (qt, _, st) = ref.unpack(x_ref), top.unpack(x_top)
    assert np.max(np.abs(qr - qt)) < 1e-9
    assert np.max(np.abs(sr[idx] * fac - st)) < 1e-9
    iu = ref.coords.u(2)
    qr = qr.copy()
    qr[iu] += 3e-3
    x_ref = ref.pack(qr, np.zeros_like(qr), sr)
    x_top = top.pack(qr, np.zeros_like(qr), sr[idx] * fac)
    a = integrate(ref, x_ref, 1.5, output_rate=50.0)
    b = integrate(top, x_top, 1.5, output_rate=50.0)
    assert a["status"] == b["status"] == "completed"
    assert np.ptp(a["rodal"][:, 2, 4]) > 1e-3
    for col in (4, 2):
        err = np.max(np.abs(a["rodal"][:, :, col] - b["rodal"][:, :, col]))
        print(f"rodal column {col}: max difference {err:.3g}")
        assert err < 1e-5
    s_a = ref.unpack(a["x"])[2][:, idx] * fac
    s_b = top.unpack(b["x"])[2]
    err = np.max(np.abs(s_a - s_b))
    print(f"internal states: max difference {err:.3g}")
    assert err < 1e-6 and np.min(np.ptp(s_a, axis=0)) > 1e-5
