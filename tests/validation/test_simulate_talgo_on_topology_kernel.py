"""``raildyn.simulate(train, track, kernel="topology")``: a Talgo set (a ``Train``) run on the
topology kernel through the public entry point agrees with its run on the Talgo kernel (the
reference, still the default) — the guard of the future switch to one kernel
(docs/findings.md "Talgo set on the topology kernel").

The two kernels give the same right-hand side to 1e-15 on straight track and over
irregularities (tests/validation/test_topology_kernel_vs_talgo.py,
test_topology_kernel_inputs.py); here the whole path is compared — checks, fade-in, initial
equilibrium, tolerances, the Dataset's variables (coupling displacements, sensors, rails) —
on the restrained 5-car set of examples/talgo_like_5.toml."""

import sys
from pathlib import Path

import numpy as np
import pytest

from raildyn.errors import InputError
from raildyn.simulation import NonlinearSystem, simulate
from raildyn.track.spec import load_track

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_topology_kernel_vs_talgo import straight, train  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def both(track, **kw):
    tr = train(restrained=True)
    runs = {k: simulate(tr, track, kernel=k, **kw) for k in ("talgo", "topology")}
    for sim in runs.values():
        assert sim.status == "completed", sim.message
    return runs["talgo"].dataset, runs["topology"].dataset


def test_straight_irregular_track_agrees_with_the_talgo_kernel():
    """5 s at 25 m/s over the B176-high track of examples/straight_irregular_b176_high.toml
    (faded in over 10 m, so that 4.5 s run over the full irregularities). Same right-hand
    side, so the runs differ by the integration only; at tight tolerances (rtol 1e-8, atol
    1e-8 m / 1e-6 m/s) by: the running gears relative to their rails and the couplings within
    2 µm of peaks of ≈ 5 and 10 mm (measured 0.3 µm), Y/Q within 1e-3 (measured 1.2e-4), ΣY
    within 60 N of a 4.2 kN peak (measured 12 N) at every instant, every carbody sensor's
    r.m.s. within 0.2 %, the assessment's mean comfort N_MV (from the carbody sensors) within
    0.5 % at the same sensor; the rails under the running gears are the same. (At the default
    tolerances for irregular track the two kernels' ΣY differ by up to 0.55 kN at an
    instant: each kernel's own ΣY moves by as much between the default and these
    tolerances, docs/findings.md "Talgo set on the topology kernel".)"""
    track = load_track(EXAMPLES / "straight_irregular_b176_high.toml")
    n = NonlinearSystem(train(restrained=True), track, 25.0).n_states // 2
    atol = np.r_[np.full(n, 1e-8), np.full(n, 1e-6)]       # positions [m, rad], velocities
    a, b = both(track, speed=25.0, t_end=5.0, output_rate=200.0, irregularity_fade_in=10.0,
                rtol=1e-8, atol=atol)
    assert (a.attrs["kernel"], b.attrs["kernel"]) == ("talgo", "topology")
    np.testing.assert_array_equal(a["sensor"].values, b["sensor"].values)
    np.testing.assert_allclose(a["rail_position"].values, b["rail_position"].values,
                               rtol=0, atol=1e-12)
    for var in ("rodal_lateral_displacement_to_rail", "coupling_lateral_displacement",
                "coupling_vertical_displacement"):
        assert np.max(np.abs(a[var].values)) > 5e-4            # it is moving
        assert np.max(np.abs(a[var].values - b[var].values)) < 2e-6, var
    assert np.max(np.abs(a["y_over_q"].values - b["y_over_q"].values)) < 1e-3
    assert np.max(np.abs(a["sum_lateral_force"].values)) > 2e3
    assert np.max(np.abs(a["sum_lateral_force"].values - b["sum_lateral_force"].values)) < 60.0
    ra = np.sqrt((a["sensor_acceleration"].values ** 2).mean(0))
    rb = np.sqrt((b["sensor_acceleration"].values ** 2).mean(0))
    assert ra.min() > 0.02                                   # m/s², a real response
    np.testing.assert_allclose(rb, ra, rtol=2e-3)
    # the assessment reads the same carbody sensors from both Datasets (a topology run names
    # the sensors' bodies, a Talgo run their kind)
    import raildyn
    from raildyn.assessment import assess_dataset
    tr = train(restrained=True)
    loads = raildyn.assemble(tr).axle_loads
    masses = np.array([g.mass for g in tr.running_gears])
    qa, qb = assess_dataset(a, loads, masses), assess_dataset(b, loads, masses)
    assert qa["N_MV"]["where"] == qb["N_MV"]["where"]
    assert qb["N_MV"]["value"] == pytest.approx(qa["N_MV"]["value"], rel=5e-3)


def test_quasi_static_values_in_the_R1500_arc_agree_with_the_talgo_kernel():
    """9 s at 50 m/s from the initial straight of examples/curve_R1500.toml into its arc
    (150 mm cant, a_nc = 0.68 m/s²; the whole set 20 m or more into the arc for the last
    second). Over the last second, per running gear: the mean position relative to the rails
    within 0.005 mm of up to 6.2 mm (flange contact; measured 0.0004 mm), the mean coupling
    displacement relative to the track under it within 0.1 mm of ≈ 36 mm (measured 0.04 mm:
    the topology kernel writes it in the car's frame, the Dataset moves it to the track under
    the coupling), the peak Y/Q within 0.002 (≈ 0.30), the mean ΣY within 0.05 kN (≈ 8 kN),
    the perceived lateral acceleration within 1e-3 m/s² (≈ 0.62). The entry transition is
    not compared here: there the Talgo kernel's chord form of the guidance offset differs
    (test_topology_kernel_vs_talgo.py::test_guidance_yaw_on_a_transition_is_the_chord_geometry)."""
    track = load_track(EXAMPLES / "curve_R1500.toml")
    a, b = both(track, speed=50.0, t_end=9.0, output_rate=50.0)
    tail = a["time"].values >= 8.0 - 1e-9
    pos = a["distance"].values[tail, None] - a["coupling_offset"].values[None, :]
    assert pos.min() > 340.0                                 # every running gear in the arc
    u_a = a["rodal_lateral_displacement_to_rail"].values[tail]
    u_b = b["rodal_lateral_displacement_to_rail"].values[tail]
    assert np.max(np.abs(u_a)) > 5e-3                        # flanging
    assert np.max(np.abs(u_a.mean(0) - u_b.mean(0))) < 5e-6
    y_a = a["coupling_lateral_displacement"].values[tail]
    y_b = b["coupling_lateral_displacement"].values[tail]
    assert np.max(np.abs(y_a)) > 0.02
    assert np.max(np.abs(y_a.mean(0) - y_b.mean(0))) < 1e-4
    assert abs(float(a["y_over_q"].values[tail].max() - b["y_over_q"].values[tail].max())) < 2e-3
    s_a = a["sum_lateral_force"].values[tail].mean(0)
    s_b = b["sum_lateral_force"].values[tail].mean(0)
    assert np.max(np.abs(s_a)) > 5e3 and np.max(np.abs(s_a - s_b)) < 50.0
    p_a = a["perceived_lateral_acceleration"].values[tail].mean(0)
    p_b = b["perceived_lateral_acceleration"].values[tail].mean(0)
    assert np.min(p_a) > 0.5 and np.max(np.abs(p_a - p_b)) < 1e-3


def test_kernel_is_checked():
    """A bad kernel name, and the Talgo kernel for a topology model, are input errors."""
    import raildyn
    tr = train(restrained=True)
    with pytest.raises(InputError, match="kernel"):
        simulate(tr, straight(), speed=30.0, t_end=0.1, kernel="exudyn")
    with pytest.raises(InputError, match="kernel"):
        simulate(raildyn.assemble(tr), straight(), speed=30.0, t_end=0.1, kernel="talgo")


def test_nonlinear_critical_speed_on_the_topology_kernel():
    """The bifurcation diagram of the restrained 5-car set on straight track (tests/
    validation/test_nonlinear_critical_speed.py::test_train_bifurcation_brackets_the_linear_
    critical_speed) run with kernel="topology" at 75 m/s: the large (4 mm) disturbance keeps
    the limit cycle the Talgo kernel gives, 0.172 mm (measured on the topology kernel 0.172
    mm; docs/findings.md "Talgo set on the topology kernel"), within 3 %; the small one
    (0.5 mm) decays to 0.041 mm on both. A rig takes no kernel."""
    from raildyn.nonlinear_stability import bifurcation_diagram, run_case
    from raildyn.nonlinear_stability.methods import NonlinearCase, _train_system
    from raildyn.simulation.topology_system import TopologySystem
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
    from test_nonlinear_model import restrained_train
    # the diagram's case at 75 m/s (its window t_end/4), run as its workers do
    case = NonlinearCase(restrained_train(), t_end=12.0, window=3.0, output_rate=100.0,
                         kernel="topology")
    assert isinstance(_train_system(case, 75.0, straight()), TopologySystem)
    small, large = (run_case((case, 75.0, a)) for a in (0.5e-3, 4e-3))
    assert small["status"] == large["status"] == "completed"
    assert large["amplitude"] == pytest.approx(0.172e-3, rel=0.03)
    assert abs(large["growth_rate"]) < 0.05                  # sustained
    assert small["amplitude"] < 0.5e-4                       # decayed (0.041 mm)
    import raildyn
    with pytest.raises(InputError, match="kernel"):
        bifurcation_diagram(raildyn.load(EXAMPLES / "wheelset_rig.toml"), [50.0, 60.0],
                            kernel="topology")


def test_initial_displacement_is_the_talgo_paths():
    """``[perturbation] kind = "initial_displacement"`` (3 mm) starts both kernels from the
    same state: every coupling and running gear moved by 3 mm, the cars not rolled (the
    topology path's generic least-squares shift would roll them by up to 1.3 mrad), to 1e-9 m
    and 1e-9 rad at t = 0; and after 1 s at 40 m/s the motion is the same within 5 µm."""
    from raildyn.track.spec import parse_track
    track = parse_track({"name": "straight", "gauge": 1.435, "contact_distance": 1.5,
                         "friction": 0.3, "rails": {"profile": "UIC60", "inclination": "1/40"},
                         "segments": [{"type": "straight", "length": 500.0}],
                         "perturbation": {"kind": "initial_displacement", "amplitude": 0.003}})
    a, b = both(track, speed=40.0, t_end=1.0, output_rate=100.0)
    for var in ("coupling_lateral_displacement", "rodal_lateral_displacement", "car_roll"):
        np.testing.assert_allclose(b[var].values[0], a[var].values[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a["rodal_lateral_displacement"].values[0], 0.003, atol=1e-9)
    for var in ("coupling_lateral_displacement", "rodal_lateral_displacement_to_rail"):
        assert np.max(np.abs(a[var].values - b[var].values)) < 5e-6, var
