"""The nonlinear kernels on another tool's contact table: DYTSI's RSGEO table for S1002/UIC60
1:40 turned into the kernel's table (``raildyn.contact.external.rigid_contact_table``), its
values and spline, its derived rigid rise and roll, its linear quantities, and the topology
kernel running the Cooperrider car on it (docs/findings.md, "Cooperrider car on DYTSI's
table")."""

from pathlib import Path

import numpy as np
import pytest

from raildyn.contact.external import (hertz_curvatures, read_external_table,
                                      rigid_contact_table)
from raildyn.contact.hertz import hertz_contact
from raildyn.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TABLE = "data/cooperrider_dytsi/RSGEO_S1002_UIC60_1in40.dat"     # relative to the example
E, NU = 2.1e11, 0.27                                               # the example's [nonlinear]
ESTAR = E / (2.0 * (1.0 - NU ** 2))


@pytest.fixture(scope="module")
def rsgeo(shared_data):
    return read_external_table(shared_data / "vehicles" / "cooperrider_dytsi"
                               / "RSGEO_S1002_UIC60_1in40.dat")


@pytest.fixture(scope="module")
def kt(rsgeo):
    return rigid_contact_table(rsgeo, E, NU)


def test_shipped_copy_is_the_shared_table(shared_data):
    shipped = (EXAMPLES / TABLE).read_bytes()
    assert shipped == (shared_data / "vehicles" / "cooperrider_dytsi"
                       / "RSGEO_S1002_UIC60_1in40.dat").read_bytes()
    assert "LGPL-3.0" in (EXAMPLES / "data" / "cooperrider_dytsi" / "README.md").read_text()


def test_hertz_curvatures_invert_hertz():
    """The curvatures fitted to an ellipse give that ellipse back (Hertz, Johnson §4.2), for
    a < b and a > b, and the ellipse scales as N^(1/3)."""
    for A, B in ((1.2, 0.9), (0.05, 0.6), (3.0, 3.0)):
        h = hertz_contact(60e3, A, B, ESTAR)
        cx, cy = hertz_curvatures(h.a, h.b, 60e3, ESTAR)
        assert cx == pytest.approx(2 * A, rel=1e-9) and cy == pytest.approx(2 * B, rel=1e-9)
        h2 = hertz_contact(2 * 60e3, A, B, ESTAR)
        assert h2.a == pytest.approx(h.a * 2 ** (1 / 3), rel=1e-12)


def test_kernel_table_is_the_tools_table_and_spline(rsgeo, kt):
    """At the nodes and between them (DYTSI's natural cubic spline, the reader's), for the
    left wheel at u and the right wheel at −u: contact angle, rolling radius, lateral
    position, Δr; the grid is the table's symmetric part (±17 mm in 0.01 mm)."""
    assert kt.u.size == 3401 and kt.u[0] == pytest.approx(-0.017) and kt.u[-1] == \
        pytest.approx(0.017)
    mid = 0.5 * (kt.u[:-1] + kt.u[1:])[::7]
    for mine, theirs in (("contact_angle", "contact_angle"), ("rolling_radius",
                         "rolling_radius"), ("lateral_distance", "wheel_contact_lateral")):
        for side in ("left", "right"):
            for u in (kt.u, mid):
                np.testing.assert_allclose(kt(u, f"{mine}_{side}"), rsgeo(u, theirs, side=side),
                                           rtol=0, atol=1e-13)
    i = np.arange(0, kt.u.size, 50)
    j = np.searchsorted(rsgeo.u, kt.u[i] - 1e-9)
    np.testing.assert_allclose(kt.data["contact_angle_left"][i],
                               rsgeo.data["contact_angle"][j], atol=1e-13)
    np.testing.assert_allclose(kt(mid, "delta_r"), rsgeo.delta_r(mid), atol=1e-15)
    # the kernel's arrays are those cubics on the same uniform grid
    x0, dx, c, _ = kt.kernel_arrays()
    assert x0 == pytest.approx(-0.017) and dx == pytest.approx(1e-5, rel=1e-9)
    assert c.shape[1] == 3400


def test_hertz_ellipse_is_the_tables_at_its_normal_force(rsgeo, kt):
    """The kernel's Hertz ellipse (from the fitted curvatures and the run's E*) at the table's
    N0 is the table's (a0, b0): exact at the nodes, to the spline's accuracy between them;
    so a = a0 (N/N0)^(1/3), b = b0 (N/N0)^(1/3), DYTSI's law."""
    for u in (-0.012, -0.005, 0.0, 0.003, 0.0089, 0.0123456):
        for side in ("left", "right"):
            N0 = float(rsgeo(u, "normal_force", side=side))
            h = hertz_contact(N0, 0.5 * float(kt(u, f"curvature_x_{side}")),
                              0.5 * float(kt(u, f"curvature_y_{side}")), ESTAR)
            tol = 1e-12 if abs(u * 1e5 - round(u * 1e5)) < 1e-6 else 1e-6
            assert h.a == pytest.approx(float(rsgeo(u, "semi_axis_a", side=side)), rel=tol)
            assert h.b == pytest.approx(float(rsgeo(u, "semi_axis_b", side=side)), rel=tol)


def test_rigid_rise_and_roll(kt):
    """Γw is even and Γθ odd, both zero at the centre; their slopes are those the contact
    angles give (normal velocity of both contact points zero); the roll agrees with the
    closure of the wheelset between the two rails, θ (eL + eR) = Δr + z_cL − z_cR, the rail
    contact heights z_c integrated along the rail contact point's path with the rail slope
    tan γ (an independent route through the same table: within 25 % from 1 mm on, the
    table's own consistency between its angles, radii and positions; the largest deviations
    at the contact point's fast moves near 7.8 and 8.85 mm, where the path integral on the
    node grid is coarse)."""
    from scipy.interpolate import CubicSpline
    u = kt.u
    d = kt.data
    np.testing.assert_allclose(d["w"], d["w"][::-1], atol=1e-12)
    np.testing.assert_allclose(d["theta"], -d["theta"][::-1], atol=1e-12)
    assert kt(0.0, "w") == 0.0 and kt(0.0, "theta") == 0.0
    # the contact normals at points between the nodes (Hermite interpolation of the slopes)
    x = np.linspace(-0.0165, 0.0165, 331) + 3.3e-6
    w1, th1 = kt(x, "w", 1), kt(x, "theta", 1)
    for side, s in (("left", 1.0), ("right", -1.0)):
        g, r, e = (kt(x, f"{k}_{side}") for k in ("contact_angle", "rolling_radius",
                                                  "lateral_distance"))
        res = -s * np.sin(g) * (1.0 + r * th1) + np.cos(g) * (w1 + s * e * th1)
        assert np.max(np.abs(res)) < 2e-3 * np.max(np.abs(w1))
    th = d["theta"]
    zc = {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        y = u + s * d[f"lateral_distance_{side}"] + d[f"rolling_radius_{side}"] * th
        z = CubicSpline(u, s * np.tan(d[f"contact_angle_{side}"]) * np.gradient(y, u))
        zc[side] = z.antiderivative()(u) - z.antiderivative()(0.0)
    closure = (d["delta_r"] + zc["left"] - zc["right"]) / (d["lateral_distance_left"]
                                                           + d["lateral_distance_right"])
    big = np.abs(u) >= 1e-3
    np.testing.assert_allclose(closure[big], th[big], rtol=0.25)
    # in flange contact the wheelset climbs: 1.5 mm of rise and 2.1 mrad of roll at 9 mm
    assert kt(0.009, "w") == pytest.approx(1.52e-3, rel=0.02)
    assert kt(0.009, "theta") == pytest.approx(2.13e-3, rel=0.02)


def test_linear_quantities_are_the_tables(rsgeo, kt):
    """The kernel table's equivalent conicity (EN 15302, raildyn.contact.conicity) is the
    reader's, 0.028, 0.031, 0.047, 0.069 at 1–4 mm (docs/findings.md), its ½ dΔr/du at 0 the
    example's linear conicity 0.02939 and its dγ/du the linear contact's 5.741 rad/m
    (raildyn.contact.tabulated_linear; DYTSI's data states no linear quantity of its own)."""
    from raildyn.contact.conicity import equivalent_conicity
    amps = np.array([1e-3, 2e-3, 3e-3, 4e-3])
    ours = equivalent_conicity(kt, amps).tan_gamma_e
    np.testing.assert_allclose(ours, rsgeo.equivalent_conicity(amps).tan_gamma_e, rtol=1e-9)
    np.testing.assert_allclose(ours, [0.0279, 0.0311, 0.0468, 0.0686], atol=2e-4)
    assert 0.5 * float(kt(0.0, "delta_r", 1)) == pytest.approx(0.02939, abs=1e-5)
    assert float(kt(0.0, "contact_angle_left", 1)) == pytest.approx(5.741, abs=1e-3)
    # the rigid gravitational stiffness W Γw″(0): Joly's w_uu of the example's [contact]
    # (5.85 1/m) within 1 %
    assert float(kt(0.0, "w", 2)) == pytest.approx(5.85, rel=0.01)


def test_description_names_the_table(tmp_path):
    from raildyn.spec.vehicles import load
    car = load(EXAMPLES / "cooperrider_car.toml", {"nonlinear.contact_table": TABLE})
    assert Path(car.nonlinear.contact_table) == (EXAMPLES / TABLE).resolve()
    assert car.nonlinear.contact_table_format == "dytsi-rsgeo"
    with pytest.raises(InputError, match="nonlinear.contact_table"):
        load(EXAMPLES / "cooperrider_car.toml", {"nonlinear.contact_table": "no/such.dat"})
    with pytest.raises(InputError, match="contact_table_format"):
        load(EXAMPLES / "cooperrider_car.toml", {"nonlinear.contact_table": TABLE,
                                                 "nonlinear.contact_table_format": "simpack"})
    bad = tmp_path / "bad.dat"
    bad.write_text("#\n0 1 2\n")
    from raildyn.simulation.system import contact_table_for
    car = load(EXAMPLES / "cooperrider_car.toml", {"nonlinear.contact_table": str(bad)})
    with pytest.raises(InputError, match="nonlinear.contact_table.*no header"):
        contact_table_for(car, None)


@pytest.fixture(scope="module")
def system():
    from raildyn.model.builders.consist import assemble_consist
    from raildyn.nonlinear_stability.methods import straight_track
    from raildyn.simulation.topology_system import TopologySystem
    from raildyn.spec.vehicles import load
    car = load(EXAMPLES / "cooperrider_car.toml", {"nonlinear.contact_table": TABLE})
    return TopologySystem(assemble_consist(car), straight_track(3000.0), 60.0)


def test_topology_kernel_on_the_table(system):
    """The Cooperrider car on DYTSI's table: the centred car stands with every wheel on the
    table's centred contact (γ = δ(0)) carrying the weight; it stays centred over 1 s at
    60 m/s; moved laterally, its wheelsets meet the flange where the table's contact angle
    passes 45° (8.82 mm): below it the flanging wheel's lateral force is small, beyond it
    several times that, with the contact angle of the flange."""
    from raildyn.simulation.equilibrium import static_equilibrium
    from raildyn.simulation.integrate import integrate
    from raildyn.simulation.topology_run import lateral_shift
    assert system.table.flange_contact_onset()["left"] == pytest.approx(8.82e-3, abs=1e-5)
    x0 = static_equilibrium(system, 0.0)
    _, W, R, lifts = system.diagnostics(0.0, x0)
    assert lifts == 0 and np.max(np.abs(R[:, 4])) < 1e-9
    np.testing.assert_allclose(W[:, :, 3], 0.0142232, atol=1e-6)
    mass = 44388.0 + 2 * 2918.9 + 4 * 1022.0
    assert W[:, :, 0].sum() == pytest.approx(9.81 * mass, rel=1e-9)
    run = integrate(system, x0, 1.0, output_rate=50.0)
    assert run["status"] == "completed"
    assert np.max(np.abs(run["rodal"][:, :, 4])) < 1e-9
    Y = {}
    for a in (7.0e-3, 8.5e-3, 8.9e-3):
        _, W, R, _ = system.diagnostics(0.0, lateral_shift(system, x0, a))
        assert R[0, 4] == pytest.approx(a, rel=1e-9)
        Y[a] = (float(W[0, 0, 1]), float(W[0, 0, 0]), float(W[0, 0, 3]))
    assert Y[7.0e-3][0] < 0.15 * Y[7.0e-3][1]
    assert Y[8.9e-3][2] > 1.1                     # on the flange (δ = 1.2 rad at 8.9 mm)
    assert Y[8.9e-3][0] > 1.5 * Y[8.9e-3][1]       # Y/Q beyond 1.5: flange contact
    assert Y[8.9e-3][0] > 5 * Y[8.5e-3][0]


def test_dytsi_elastic_normal_force_law():
    """N = N0 (1 + Δq/q0)^(3/2): N0 at the table's state (Δq = 0 at z = φ = 0 for any y), the
    normal stiffness 1.5 N0/q0, Hertz's force–approach law (raildyn.contact.hertz: the
    approach scales as N^(2/3)), zero on lift-off; Δq to first order −(z ± a_w φ) cos δ."""
    from raildyn.contact.elastic import dytsi_penetration_change, elastic_normal_force
    for side in ("left", "right"):
        assert dytsi_penetration_change(side, 0.004, 0.0, 0.0, 0.3, 0.74, 0.43) == \
            pytest.approx(0.0, abs=1e-15)
        z, phi, d, aw = 2e-6, 3e-6, 0.05, 0.756
        s = 1.0 if side == "left" else -1.0
        assert dytsi_penetration_change(side, 0.001, z, phi, d, aw, 0.425) == pytest.approx(
            -(z + s * aw * phi) * np.cos(d), rel=0.02)
    N0, q0 = 66661.0, 7.01e-5
    assert elastic_normal_force(N0, q0, 0.0) == N0
    h = 1e-10
    assert (elastic_normal_force(N0, q0, h) - elastic_normal_force(N0, q0, -h)) / (2 * h) == \
        pytest.approx(1.5 * N0 / q0, rel=1e-6)
    assert elastic_normal_force(N0, q0, -q0) == 0.0 and elastic_normal_force(N0, q0, -2 * q0) \
        == 0.0
    h1, h2 = hertz_contact(N0, 1.2, 1.0, ESTAR), hertz_contact(1.7 * N0, 1.2, 1.0, ESTAR)
    dq = h2.approach - h1.approach
    assert elastic_normal_force(N0, h1.approach, dq) == pytest.approx(1.7 * N0, rel=1e-9)


def test_rigid_substitute_against_dytsis_elastic_law_quasi_statically(rsgeo, kt):
    """The effect estimate of docs/findings.md: a wheelset under the Cooperrider's axle load
    (primary preloads + its weight, 133.2 kN) against a frame fixed in roll (primary roll
    stiffness 2 k3 s1²), no creep forces. DYTSI's law (z, φ solved for vertical and roll
    equilibrium, its roll moment a_w (N_z − N_y φ), no r N_y) against the kernel's rigid
    contact on the same table (normal forces from the vertical and roll rows with the table's
    Γθ): the lateral resultant of the normal forces agrees within 1.5 % up to 1 mm, DYTSI's is
    3–6 % lower at 5–7 mm (the hunting cycle's amplitudes on this table) and 10–16 % lower at
    8–8.5 mm, approaching the flange."""
    from scipy.optimize import fsolve

    from raildyn.contact.elastic import dytsi_penetration_change, elastic_normal_force
    P = 2 * 61589.4 + 1022.0 * 9.81
    kr = 2 * 3.646e6 * 0.62 ** 2

    def wheel(y, side):
        return [float(rsgeo(y, k, side=side)) for k in ("contact_angle", "wheel_contact_lateral",
                                                         "rolling_radius", "normal_force",
                                                         "penetration")]

    def dytsi(y):
        W = {s: wheel(y, s) for s in ("left", "right")}

        def res(x, full=False):
            z, ph = x
            Fy, Fz, M = 0.0, 0.0, 0.0
            for side, s in (("left", 1.0), ("right", -1.0)):
                d, aw, r, N0, q0 = W[side]
                N = elastic_normal_force(N0, q0, dytsi_penetration_change(side, y, z, ph, d,
                                                                          aw, r))
                Ny, Nz = -s * N * np.sin(d + s * ph), N * np.cos(d + s * ph)
                Fy, Fz, M = Fy + Ny, Fz + Nz, M + s * aw * (Nz - Ny * ph)
            return Fy if full else [Fz - P, M - kr * ph]
        return res(fsolve(res, [0.0, 0.0], xtol=1e-13), True)

    def rigid(y):
        g, r, e = ([float(kt(y, f"{k}_{s}")) for s in ("left", "right")]
                   for k in ("contact_angle", "rolling_radius", "lateral_distance"))
        A = [[np.cos(g[0]), np.cos(g[1])],
             [e[0] * np.cos(g[0]) - r[0] * np.sin(g[0]), -e[1] * np.cos(g[1]) + r[1] * np.sin(g[1])]]
        NL, NR = np.linalg.solve(A, [P, kr * float(kt(y, "theta"))])
        return -NL * np.sin(g[0]) + NR * np.sin(g[1])

    ratio = {y: dytsi(y) / rigid(y) for y in (0.5e-3, 1e-3, 5e-3, 6.6e-3, 7e-3, 8e-3, 8.5e-3)}
    assert all(abs(ratio[y] - 1.0) < 0.015 for y in (0.5e-3, 1e-3))
    assert all(0.94 < ratio[y] < 0.97 for y in (5e-3, 6.6e-3, 7e-3))
    assert all(0.84 < ratio[y] < 0.90 for y in (8e-3, 8.5e-3))
    # the rigid resultant is the kernel's generalised force −P Γw′ − kr Γθ Γθ′ (virtual work)
    y = 6.6e-3
    assert rigid(y) == pytest.approx(-P * float(kt(y, "w", 1)) - kr * float(kt(y, "theta"))
                                     * float(kt(y, "theta", 1)), rel=2e-3)


def test_nonlinear_critical_speed_on_dytsis_table():
    """Short version of docs/findings.md's runs (the fold near 70 m/s): from 6 mm the hunting
    cycle holds at 74 m/s (5.5 mm after 20 s there; 4–7 mm here after 8 s) and dies out at
    66 m/s; from 0.5 mm the car returns to the centre at 74 m/s (subcritical: the linear
    critical speed is 108.4 m/s)."""
    from raildyn.nonlinear_stability import bifurcation_diagram
    from raildyn.spec.vehicles import load
    car = load(EXAMPLES / "cooperrider_car.toml", {"nonlinear.contact_table": TABLE})
    bif = bifurcation_diagram(car, [66.0, 74.0], t_end=8.0, window=2.0, workers=1)
    small, large = bif.amplitude[:, 0], bif.amplitude[:, 1]
    assert 4e-3 < large[1] < 7e-3 and bool(bif.sustained[1, 1])
    assert large[0] < 0.5e-3 and not bool(bif.sustained[0, 1])
    assert small[1] < 1e-4


def test_kernel_linearised_on_dytsis_table_is_near_the_linear_model():
    """The kernel's Jacobian at the centred equilibrium on DYTSI's table: its hunting mode
    (3.5–6.5 Hz; the undamped bogie pitch at 7.95 Hz left out) crosses at 111.1 m/s, 4.73 Hz,
    against the linear model's 108.4 m/s, 4.68 Hz on Joly's circles fitted to the same table
    at the centre (docs/findings.md): within 3 %, the kernel taking raildyn's Kalker
    coefficients (+0.4 m/s on the linear model) and the table's own derivatives (Γθ′(0)
    0.0192 against Joly's κ 0.0190, Γw″(0) 5.83 against 5.85 1/m, the contact point's motion
    on the wheel) instead of the fitted circles."""
    from raildyn.model.builders.consist import assemble_consist
    from raildyn.nonlinear_stability.methods import straight_track
    from raildyn.simulation.equilibrium import static_equilibrium
    from raildyn.simulation.topology_system import TopologySystem
    from raildyn.spec.vehicles import load
    model = assemble_consist(load(EXAMPLES / "cooperrider_car.toml",
                                  {"nonlinear.contact_table": TABLE}))
    track = straight_track(3000.0)

    def hunting(V):
        S = TopologySystem(model, track, V)
        J = np.zeros((S.n_states, S.n_states))
        S.jac(0.0, static_equilibrium(S, 0.0), np.zeros(S.n_states), J)
        lam = np.linalg.eigvals(J)
        f = np.abs(lam.imag) / (2 * np.pi)
        lam = lam[(f > 3.5) & (f < 6.5)]
        k = int(np.argmax(lam.real))
        return lam[k].real, abs(lam[k].imag) / (2 * np.pi)

    lo, hi = 104.0, 116.0
    assert hunting(lo)[0] < 0 < hunting(hi)[0]
    for _ in range(6):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if hunting(mid)[0] > 0 else (mid, hi)
    assert 0.5 * (lo + hi) == pytest.approx(111.1, abs=0.3)
    assert 108.4 < lo and hi < 1.03 * 108.4
    assert hunting(hi)[1] == pytest.approx(4.73, abs=0.03)


def test_talgo_kernel_takes_the_same_table():
    """The articulated set's kernel (simulation.system.NonlinearSystem) reads the same
    [nonlinear] contact_table: its table is DYTSI's (±17 mm) and its centred rodales stand on
    the table's centred contact angle."""
    from raildyn.nonlinear_stability.methods import straight_track
    from raildyn.simulation import NonlinearSystem, static_equilibrium
    from raildyn.spec.vehicles import load
    train = load(EXAMPLES / "talgo_like_5.toml",
                 {"nonlinear.contact_table": str(EXAMPLES / TABLE)})
    S = NonlinearSystem(train, straight_track(3000.0), 50.0)
    assert S.table.attrs["format"] == "dytsi-rsgeo" and S.table.u[-1] == pytest.approx(0.017)
    _, W, _, lifts = S.diagnostics(0.0, static_equilibrium(S, 0.0))
    assert lifts == 0
    np.testing.assert_allclose(W[:, :, 3], 0.0142232, atol=1e-6)
