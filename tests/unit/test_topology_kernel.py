"""The topology kernel: named data, compiled laws against the linear matrices, linearisation,
energy, static wheel loads — for the Talgo set and a conventional car on two bogies."""

import dataclasses
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numba
import numpy as np
import pytest

from raildyn.contact.linear import joly_geometry
from raildyn.errors import InputError
from raildyn.linear.modal import state_matrix
from raildyn.model.builders import model_from_topology
from raildyn.model.builders.talgo import assemble_talgo
from raildyn.model.kind_laws import LAW_IDS, LAW_STATES, element_law, law_parameters
from raildyn.model.kinds import KINDS, BuildContext, check_params
from raildyn.model.topology import (
    Body,
    Connection,
    Constraint,
    Coordinate,
    Marker,
    Topology,
    eliminate,
    point_terms,
)
from raildyn.model.track_inputs import track_rows
from raildyn.simulation import static_equilibrium
from raildyn.simulation import topology_kernel as tk
from raildyn.simulation.integrate import integrate
from raildyn.simulation.topology_system import TopologySystem
from raildyn.spec.train import ModelOptions, NonlinearData, parse
from raildyn.track.spec import load_track, parse_track

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
V = 30.0


def talgo_train(damping=1.0, restrained=True, gravity_roll=False):
    raw = tomllib.loads((EXAMPLES / "talgo_like_5.toml").read_text())
    raw.setdefault("model", {})["carbody_gravity_roll"] = gravity_roll
    if restrained:
        end = dict(condition="restrained", lateral_stiffness=2e6, lateral_damping=2e5 * damping,
                   yaw_stiffness=5e7, yaw_damping=1e6 * damping)
        raw["rear_end"], raw["front_end"] = dict(end), dict(end)
    for key in ("vertical_damping", "lateral_damping"):
        raw["suspensions"]["air"][key] *= damping
    for key in ("yaw_damping", "roll_damping", "pitch_damping"):
        raw["intercar_types"]["standard"][key] *= damping
    return parse(raw)


def straight_track(length=2000.0):
    return parse_track({"name": "straight", "gauge": 1.435, "contact_distance": 1.5,
                        "friction": 0.3, "rails": {"profile": "UIC60", "inclination": "1/40"},
                        "segments": [{"type": "straight", "length": length}]})


def _contact_data():
    base = talgo_train()
    con = dataclasses.replace(base.contact, f11=6.5e6)
    return con, joly_geometry(con.gamma0, con.e0, con.r0, con.rho_wheel, con.rho_rail)


_C5 = ("y", "z", "roll", "pitch", "yaw")


def _own_coordinates(body, dofs=_C5):
    return [Coordinate(f"{body.name} {d}", (((body.name, d), 1.0),), "m" if d in "yz" else "rad")
            for d in dofs]


def _bogie(k, x, first_station, n_stations, con, geo, damping):
    """Bogie ``k`` (1-based) centred at x along the train with two solid wheelsets 2.5 m apart:
    its bodies, primary connections, contact constraints and coordinates."""
    hb = 0.6
    bm = [Marker("bolster", 0.0, 0.0, 0.9 - hb), Marker("yaw L", 2.0, 1.3, 0.0),
          Marker("yaw R", 2.0, -1.3, 0.0)]
    for a, xa in (("1", -1.25), ("2", 1.25)):
        for side, y in (("L", 1.0), ("R", -1.0)):
            bm.append(Marker(f"box {a}{side}", xa, y, con.r0 - hb))
    bogie = Body(f"bogie {k}", "bogie", 3.0e3, (2.0e3, 3.0e3, 3.5e3), markers=tuple(bm), x=x,
                 height=hb)
    bodies, conns, cons, coords = [bogie], [], [], _own_coordinates(bogie)
    for i, (a, xa) in enumerate((("1", -1.25), ("2", 1.25))):
        j = first_station + i
        ws = Body(f"wheelset {j + 1}", "wheelset", 1.5e3, (800.0, 0.0, 800.0),
                  dofs=("y", "z", "roll", "yaw"),
                  markers=(Marker("box L", 0.0, 1.0, 0.0), Marker("box R", 0.0, -1.0, 0.0)),
                  station=j, x=x + xa, height=con.r0, spin_inertia=120.0, wheel_radius=con.r0)
        bodies.append(ws)
        rows = track_rows(j, n_stations, geo, con.e0, con.r0)
        cons.append(Constraint(f"contact {j + 1} vertical", (((ws.name, "z"), 1.0),),
                               rows["level"], kind="contact"))
        cons.append(Constraint(f"contact {j + 1} roll", (((ws.name, "roll"), 1.0),
                                                          ((ws.name, "y"), -geo.roll_slope)),
                               rows["theta"], kind="contact"))
        coords += _own_coordinates(ws, ("y", "yaw"))
        conns.append(Connection(f"contact {j + 1}", "wheel_rail_contact", ws.name, "",
                                "track", station=j))
        for side in ("L", "R"):
            conns.append(Connection(
                f"primary {j + 1}{side}", "spring_damper", bogie.name, f"box {a}{side}",
                ws.name, f"box {side}", params=check_params("spring_damper", dict(
                    kx=1.0e7, ky=5.0e6, kz=1.0e6, cz=1.0e4 * damping), "p")))
    return bodies, conns, cons, coords


def _secondary(car, car_marker, bogie, k, damping, dampers):
    """Air-spring pair, anti-roll bar, bump stop and (optionally) yaw and lateral dampers
    between a carbody marker and a bogie's bolster."""
    conns = [Connection(f"secondary {k}", "air_spring_pair", car.name, car_marker, bogie.name,
                        "bolster", params=check_params("air_spring_pair", dict(
                            lateral_stiffness=1.5e5, lateral_damping=1e4 * damping,
                            vertical_stiffness=3e5, vertical_damping=2e4 * damping,
                            semi_spacing=1.0), "s")),
             Connection(f"anti-roll bar {k}", "anti_roll_bar", car.name, car_marker,
                        bogie.name, "bolster",
                        params=check_params("anti_roll_bar", dict(k_roll=1.0e6), "a")),
             Connection(f"bump stop {k}", "bump_stop", car.name, car_marker, bogie.name,
                        "bolster", params=check_params(
                            "bump_stop", dict(clearance=0.03, stiffness=5e6), "b"))]
    if dampers:
        for side in ("L", "R"):
            conns.append(Connection(
                f"yaw damper {k}{side}", "series_damper", car.name, f"{car_marker} yaw {side}",
                bogie.name, f"yaw {side}", params=check_params(
                    "series_damper", dict(axis="x", series_stiffness=5e6, damping=2e5,
                                          blow_off_force=8e3, blow_off_damping=1e4), "y")))
        conns.append(Connection(
            f"lateral damper {k}", "series_damper", car.name, car_marker, bogie.name,
            "bolster", params=check_params(
                "series_damper", dict(axis="y", series_stiffness=3e6, damping=3e4), "l")))
    return conns


def _car_markers(name, x, hc):
    out = [Marker(name, x, 0.0, 0.9 - hc)]
    for side, y in (("L", 1.3), ("R", -1.3)):
        out.append(Marker(f"{name} yaw {side}", x + 2.0, y, 0.6 - hc))
    return out


def _model(name, bodies, conns, cons, coords, n_stations, con, geo):
    topo = Topology(tuple(bodies), tuple(conns), tuple(cons), tuple(coords), n_stations)
    desc = SimpleNamespace(name=name, contact=con, nonlinear=NonlinearData(),
                           options=ModelOptions())
    return model_from_topology(desc, topo, contact=con, geometry=geo,
                               solid=(True,) * n_stations, gravity=9.81)


def bogie_car(damping=1.0, dampers=True):
    """A conventional car on two bogies with two solid wheelsets each, built with the topology
    API: primary spring–dampers per axlebox, secondary air-spring pairs, anti-roll bars,
    yaw dampers (series, axis x) and lateral dampers (series, axis y), lateral bump stops with
    a 30 mm clearance. Representative parameters (not a particular vehicle)."""
    con, geo = _contact_data()
    hc, xc = 1.7, 10.75          # car centre height above the rail, from the rear wheelset [m]
    car = Body("car 1", "carbody", 40e3, (1.0e5, 2.0e6, 2.0e6), markers=tuple(
        _car_markers("rear bolster", -9.5, hc) + _car_markers("front bolster", 9.5, hc)),
        x=xc, height=hc)
    bodies, conns, cons, coords = [car], [], [], _own_coordinates(car)
    for k, (name, xb) in enumerate((("rear", -9.5), ("front", 9.5))):
        b, c, k_, q = _bogie(k + 1, xc + xb, 2 * k, 4, con, geo, damping)
        bodies += b
        cons += k_
        coords += q
        conns += _secondary(car, f"{name} bolster", b[0], k + 1, damping, dampers) + c
    return _model("bogie car", bodies, conns, cons, coords, 4, con, geo)


def jakobs_pair(damping=1.0, dampers=True):
    """Two carbodies articulated (spherical joint) above a shared middle bogie, on three
    bogies with two solid wheelsets each (a Jakobs set's unit): the rear car has its own five
    coordinates, the front car only its rotations (its articulation point follows the rear
    car's front end); secondary suspension from each bogie to the car(s) above it, an
    inter-car rotational spring–damper at the joint. Representative parameters."""
    con, geo = _contact_data()
    hc, a = 1.7, 18.7                  # car height above the rail, articulation spacing [m]
    x0 = 1.25
    cars = []
    for k in range(2):
        xc = x0 + (k + 0.5) * a
        markers = [Marker("rear", -0.5 * a, 0.0, 0.9 - hc), Marker("front", 0.5 * a, 0.0,
                                                                  0.9 - hc)]
        markers += _car_markers("rear bolster", -0.5 * a + (0.0 if k == 0 else 1.0), hc)
        markers += _car_markers("front bolster", 0.5 * a - (1.0 if k == 0 else 0.0), hc)
        cars.append(Body(f"car {k + 1}", "carbody", 30e3, (0.8e5, 1.5e6, 1.5e6),
                         markers=tuple(markers), x=xc, height=hc))
    bodies, conns, cons = list(cars), [], []
    coords = _own_coordinates(cars[0]) + _own_coordinates(cars[1], ("roll", "pitch", "yaw"))
    for axis in ("y", "z"):
        cons.append(Constraint(f"articulation {axis}", point_terms(cars[0], "front", axis)
                               + tuple((key, -v) for key, v in
                                       point_terms(cars[1], "rear", axis))))
    sec = [(cars[0], "rear bolster"), None, (cars[1], "front bolster")]
    for k in range(3):
        b, c, k_, q = _bogie(k + 1, x0 + k * a, 2 * k, 6, con, geo, damping)
        bodies += b
        cons += k_
        coords += q
        conns += c
        if k == 1:      # the shared bogie carries both cars, 1 m either side of the joint
            conns += _secondary(cars[0], "front bolster", b[0], 21, damping, False)
            conns += _secondary(cars[1], "rear bolster", b[0], 22, damping, False)
        else:
            conns += _secondary(*sec[k], b[0], k + 1, damping, dampers)
    conns.append(Connection("inter-car", "rotational_spring_damper", cars[1].name, "rear",
                            cars[0].name, "front", params=check_params(
                                "rotational_spring_damper", dict(
                                    k_yaw=1e6, k_roll=5e5, c_yaw=2e5 * damping,
                                    c_roll=2e4 * damping), "i")))
    return _model("Jakobs pair", bodies, conns, cons, coords, 6, con, geo)


def central_jacobian(system, t, x, h=1e-7):
    n = system.n_states
    J = np.empty((n, n))
    for i in range(n):
        dx = np.zeros(n)
        dx[i] = h
        J[:, i] = (system.fun(t, x + dx) - system.fun(t, x - dx)) / (2 * h)
    return J


def test_named_data_fields_are_the_layout():
    """The kernel's data structure has exactly the fields of LAYOUT, each typed and
    documented, and a system fills every one of them (with arrays of the sizes its LAYOUT
    entry names) with the type LAYOUT gives: the structure's one compiled type."""
    names = [n for n, _, _ in tk.LAYOUT]
    assert len(names) == len(set(names))
    assert tuple(names) == tk.KernelData._fields
    assert all(doc.strip() for _, _, doc in tk.LAYOUT)
    assert {code for _, code, _ in tk.LAYOUT} <= set(tk.FIELD_TYPES)
    system = TopologySystem(assemble_talgo(talgo_train()), straight_track(), V, contact="joly")
    D = system.data
    assert D.nq == len(system.model.coordinate_names)
    assert D.t_ptr.shape == (D.nb + 1,) and D.g_ptr.shape == (D.nb + 1,)
    assert D.el_row.shape == (D.n_el + 1,) and D.body_dof.shape[1] == 5
    assert D.n_ct == 6 and D.diag_w.shape == (6, 2, len(tk.DIAG_WHEEL))
    # the compiled structure has the same fields and the one static type, and shares the
    # arrays with the Python view
    assert numba.typeof(system._kd) == tk.STRUCT_TYPE
    assert list(tk.STRUCT_TYPE.field_dict) == names
    D.w_N[:] = 1.0
    assert np.all(D.w_N == 1.0)
    system.reset()
    assert np.all(D.w_N == 0.0)
    with pytest.raises(ValueError, match="LAYOUT"):
        tk.kernel_struct(dataclasses.make_dataclass("X", ["a"])(1))
    # a field of another type than LAYOUT's is refused, naming it (the cached constructor and
    # the direct callbacks are compiled for STRUCT_TYPE only)
    with pytest.raises(ValueError, match="'w_N' is array\\(float32"):
        tk.kernel_struct(D._replace(w_N=D.w_N.astype(np.float32)))
    with pytest.raises(ValueError, match="'par' is array\\(float64, 1d, A\\)"):
        tk.kernel_struct(D._replace(par=np.repeat(D.par, 2)[::2]))
    with pytest.raises(ValueError, match="'nq' is float64"):
        tk.kernel_struct(D._replace(nq=float(D.nq)))


def _kind_fixture(kind, params):
    """One element of ``kind`` between two free bodies 1 m apart (markers off-centre)."""
    if kind in ("track_restraint", "frame_restraint"):
        other = "track" if kind == "track_restraint" else "frame"
        conn = Connection("e", kind, "a", "m", other, params=check_params(kind, params, "e"),
                          station=0)
    else:
        conn = Connection("e", kind, "a", "m", "b", "m", params=check_params(kind, params, "e"),
                          station=0)
    red = eliminate(_kind_topology(conn), 0.75)
    return conn, KINDS[kind].build(conn, BuildContext(red))


def _kind_topology(conn):
    """The two free bodies of :func:`_kind_fixture` joined by ``conn``."""
    a = Body("a", "carbody", 1e3, (1.0, 1.0, 1.0), markers=(Marker("m", 0.5, 0.3, -0.2),), x=1.0)
    b = Body("b", "bogie", 1e3, (1.0, 1.0, 1.0), markers=(Marker("m", -0.5, 0.3, 0.1),), x=0.0)
    coords = tuple(Coordinate(f"{bb.name}{d}", (((bb.name, d), 1.0),))
                   for bb in (a, b) for d in ("y", "z", "roll", "pitch", "yaw"))
    return Topology((a, b), (conn,), (), coords, 1)


_CURVE = dict(velocities=[0.0, 0.05, 0.3], forces=[0.0, 1e4, 2.5e4])   # slope 2e5 at 0

KIND_CASES = [
    ("spring_damper", dict(kx=1e6, ky=2e5, kz=3e5, cx=1e3, cy=2e3, cz=3e4)),
    ("coupler", dict(kx=5e6, ky=1e6, cz=1e4)),
    ("rotational_spring_damper", dict(k_yaw=2e6, k_roll=6e5, c_yaw=4e5, c_roll=3e4,
                                      c_pitch=1e5)),
    ("anti_roll_bar", dict(k_roll=1.5e6)),
    ("air_spring_pair", dict(lateral_stiffness=1.2e5, lateral_damping=1e4,
                             vertical_stiffness=3e5, vertical_damping=1.5e4, semi_spacing=1.0)),
    ("nishimura_air_springs", dict(k1=1e5, k2=4e5, k3=2e5, c=3e4, semi_spacing=1.0)),
    ("series_damper", dict(axis="y", series_stiffness=5e6, damping=2e5, blow_off_force=8e3,
                           blow_off_damping=1e4)),
    ("series_damper", dict(axis="x", series_stiffness=5e6, damping=2e5, **_CURVE)),
    ("rotational_series_damper", dict(rotation="yaw", series_stiffness=5e6, damping=2e5,
                                      lever_arm=1.2)),
    ("rotational_series_damper", dict(rotation="yaw", series_stiffness=5e6, damping=2e5,
                                      lever_arm=1.2, **_CURVE)),
    ("bump_stop", dict(clearance=0.0, stiffness=5e6)),
    ("track_restraint", dict(lateral_stiffness=2e6, lateral_damping=2e5, yaw_stiffness=5e7,
                             yaw_damping=1e6)),
    ("frame_restraint", dict(lateral_stiffness=1e6, lateral_damping=1e4, yaw_stiffness=2e6,
                             yaw_damping=1e4)),
]
KIND_IDS = [c[0] + (" curve" if "forces" in c[1] else "") for c in KIND_CASES]


def test_every_kind_has_a_compiled_law_and_a_check():
    """Every registered element kind names a compiled law of model.kind_laws (or is the
    wheel–rail contact, the kernel's own code), and each is in the law-at-rest check below."""
    for name, kind in KINDS.items():
        assert kind.law in LAW_IDS or kind.law == "wheel_rail_contact", name
    checked = {c[0] for c in KIND_CASES}
    assert checked == {n for n, k in KINDS.items() if k.law != "wheel_rail_contact"}


def _law_jacobians(law, par, m, ns, h=1e-7):
    """Central differences at rest of a compiled law: ∂f/∂d, ∂f/∂ḋ, ∂f/∂s, ∂ṡ/∂d, ∂ṡ/∂ḋ,
    ∂ṡ/∂s (f: local forces, s: internal states)."""
    def call(d, dd, s):
        f, sdot = np.zeros(m), np.zeros(max(ns, 1))
        element_law(LAW_IDS[law], d, dd, m, par, 0, np.concatenate([s, [0.0]]), 0, f, sdot)
        return f, sdot[:ns]
    zm, zs = np.zeros(m), np.zeros(ns)
    out = []
    for which, n in ((0, m), (1, m), (2, ns)):
        Jf, Js = np.zeros((m, n)), np.zeros((ns, n))
        for i in range(n):
            args_p, args_m = [zm.copy(), zm.copy(), zs.copy()], [zm.copy(), zm.copy(), zs.copy()]
            args_p[which][i], args_m[which][i] = h, -h
            (fp, sp), (fm, sm) = call(*args_p), call(*args_m)
            Jf[:, i], Js[:, i] = (fp - fm) / (2 * h), (sp - sm) / (2 * h)
        out.append((Jf, Js))
    (fd, sd), (fv, sv), (fs, ss) = out
    return fd, fv, fs, sd, sv, ss


@pytest.mark.parametrize("kind, params", KIND_CASES, ids=KIND_IDS)
def test_compiled_law_at_rest_is_the_linear_element(kind, params):
    """Each kind's compiled law linearised at rest (central differences) is its linear
    element: ∂f/∂d and ∂f/∂ḋ are the stiffness and damping its build gives the linear model
    (plus the series stiffness, for a Maxwell element's instantaneous response), and the
    dynamic stiffness f/d at 0.3, 3 and 30 rad/s, internal states included, is the linear
    element's, K + iωC + k_s iω c/(k_s + iω c) per series coordinate — whatever internal
    states the law keeps (the Nishimura springs' branch deflections, the dampers' strokes).
    A series law's f = k_s (d − σ) and σ̇ = f / c at rest are the linear Maxwell element's
    itself (series_stiffness, series_damping), with or without a force–velocity curve."""
    conn, elements = _kind_fixture(kind, params)
    assert elements, "the kind gives a linear element here"
    law = KINDS[kind].law
    assert LAW_STATES[law] == (2 if kind == "nishimura_air_springs"
                               else 1 if "series" in kind else 0)
    for e in elements:
        m = len(e.local)
        ns = LAW_STATES[law]
        par = law_parameters(e, conn.params, kind)
        fd, fv, fs, sd, sv, ss = _law_jacobians(law, par, m, ns)
        Ke = e.stiffness if e.stiffness is not None else np.zeros((m, m))
        Ce = e.damping if e.damping is not None else np.zeros((m, m))
        ks = e.series_stiffness if e.series_stiffness is not None else np.zeros(m)
        cs = e.series_damping if e.series_damping is not None else np.ones(m)
        assert (e.series_stiffness is not None) == (ns > 0)
        scale = max(1.0, np.abs(Ke).max(), ks.max())
        np.testing.assert_allclose(fd, Ke + np.diag(ks), rtol=1e-7, atol=1e-9 * scale)
        np.testing.assert_allclose(fv, Ce, rtol=1e-7, atol=1e-9 * max(1.0, np.abs(Ce).max()))
        for w in (0.3, 3.0, 30.0):
            H = fd + 1j * w * fv
            if ns:
                H = H + fs @ np.linalg.solve(1j * w * np.eye(ns) - ss, sd + 1j * w * sv)
            H_lin = Ke + 1j * w * Ce + np.diag(ks * (1j * w * cs) / (ks + 1j * w * cs))
            np.testing.assert_allclose(H, H_lin, rtol=1e-6, atol=1e-8 * scale)
        if law == "series_damper":
            assert fs[0, 0] == pytest.approx(-ks[0], rel=1e-7)
            assert sd[0, 0] == pytest.approx(ks[0] / cs[0], rel=1e-7)
            assert ss[0, 0] == pytest.approx(-ks[0] / cs[0], rel=1e-7)
            assert np.all(fv == 0.0) and np.all(sv == 0.0)


def test_a_kind_is_one_module():
    """Every kind and every compiled law is registered by a module of raildyn.model.kinds
    (the package imports all its modules: nothing else lists them), the kernel numbers every
    registered law (a number fixed by its name), and the dispatcher built from the registry
    dispatches each: a law added to the registry, here a toy law f = 7 d registered like a
    module's, is reached by its number without any other edit; a number no law has gives NaN."""
    import raildyn.model.kind_laws as kl
    from raildyn.model import kinds as kinds_pkg
    from raildyn.model.kinds import LAWS, Law
    modules = {f"raildyn.model.kinds.{name}" for name in kinds_pkg.MODULES}
    for name, kind in KINDS.items():
        assert kind.build.__module__ in modules, name
    for name, L in LAWS.items():
        assert L.function.py_func.__module__ in modules, name
    assert set(LAW_IDS) == set(LAWS) and len(set(LAW_IDS.values())) == len(LAWS)
    src = kl.dispatcher_source(list(LAW_IDS.values()))
    assert all(f"law == {n}:" in src for n in LAW_IDS.values())

    @numba.njit
    def toy(d, dd, m, par, p0, s, s0, f, sdot):
        f[0] = par[p0] * d[0]
    toy_law = Law("toy law", toy, 0, "k [N/m]", "f = k d")
    dispatch = kl._dispatcher(list(LAWS.values()) + [toy_law], cache=False)
    f, s = np.zeros(1), np.zeros(1)
    dispatch(kl._law_id("toy law"), np.array([2.0]), np.zeros(1), 1, np.array([7.0]), 0, s, 0,
             f, s)
    assert f[0] == 14.0
    dispatch(LAW_IDS["bump_stop"], np.array([0.04]), np.zeros(1), 1, np.array([5e6, 0.03]), 0,
             s, 0, f, s)
    assert f[0] == pytest.approx(5e6 * 0.01)
    element_law(kl._law_id("toy law"), np.array([2.0]), np.zeros(1), 1, np.array([7.0]), 0, s,
                0, f, s)
    assert np.isnan(f[0])           # the registered dispatcher does not know the toy law


def test_nonlinear_laws_beyond_rest():
    """Away from rest: the bump stop is free inside its clearance and k (|d| − g) beyond it;
    the series damper blows off (stroke rate F_b/c + (F − F_b)/c_b above F_b)."""
    par = np.array([5e6, 0.03])
    f, s = np.zeros(1), np.zeros(1)
    for d, expect in ((0.02, 0.0), (0.04, 5e6 * 0.01), (-0.05, -5e6 * 0.02)):
        element_law(LAW_IDS["bump_stop"], np.array([d]), np.zeros(1), 1, par, 0, s, 0, f, s)
        assert f[0] == pytest.approx(expect)
    par = np.array([5e6, 2e5, 8e3, 1e4, 1.0, 1.0, 0.0])
    sdot = np.zeros(1)
    element_law(LAW_IDS["series_damper"], np.array([0.004]), np.zeros(1), 1, par, 0,
                np.zeros(1), 0, f, sdot)
    assert f[0] == pytest.approx(2e4)
    assert sdot[0] == pytest.approx(8e3 / 2e5 + 12e3 / 1e4)
    # a force–velocity table (0, 0), (0.05 m/s, 10 kN), (0.3 m/s, 25 kN), read inversely: a
    # damper force of 15 kN strokes at 0.05 + 5/15 · 0.25 m/s, −30 kN (beyond the table, its
    # last slope) at −(0.3 + 5/15 · 0.25); on a rotation (the pair at ±1.2 m, law parameters
    # of the kind) the moment is 2 d F and the stroke rate is d times the state's
    for kind, extra, a in (("series_damper", dict(axis="x"), 1.0),
                           ("rotational_series_damper", dict(rotation="yaw", lever_arm=1.2),
                            2.4)):
        conn, (e,) = _kind_fixture(kind, dict(series_stiffness=5e6, damping=2e5, **extra,
                                              **_CURVE))
        par = law_parameters(e, conn.params, kind)
        K = e.series_stiffness[0]
        b = 1.0 if a == 1.0 else 1.2
        for force, rate in ((1.5e4, 0.05 + 0.25 / 3), (-3e4, -(0.3 + 0.25 / 3))):
            element_law(LAW_IDS["series_damper"], np.array([a * force / K]), np.zeros(1), 1,
                        par, 0, np.zeros(1), 0, f, sdot)
            assert f[0] == pytest.approx(a * force, rel=1e-12)
            assert sdot[0] == pytest.approx(rate / b, rel=1e-12)
    # with a clearance the linear model has no element (no force about the centre), but the
    # kernel has the stop, on the rows of the stop without clearance (its law: free inside)
    conn, none = _kind_fixture("bump_stop", dict(clearance=0.01, stiffness=1e6))
    assert none == []
    _, (stiff,) = _kind_fixture("bump_stop", dict(clearance=0.0, stiffness=1e6))
    red = eliminate(_kind_topology(conn), 0.75)
    (e,) = KINDS["bump_stop"].kernel_elements(conn, BuildContext(red))
    np.testing.assert_array_equal(e.J, stiff.J)
    assert np.all(e.stiffness == 0.0)
    system = TopologySystem(bogie_car(), straight_track(), V, contact="joly")
    assert sum(c.kind == "bump_stop" for c, _ in system._elements) == 2


def _linearisation_error(model, **kw):
    system = TopologySystem(model, straight_track(), V, contact="joly", **kw)
    x0 = static_equilibrium(system, 0.0)
    J = central_jacobian(system, 0.0, x0)
    A = state_matrix(model, V)
    Jc = np.full_like(J, np.nan)                 # the system fills its band only
    system.jac(0.0, x0, None, Jc)
    a = system.arrays
    order = np.concatenate([a["pos_q"], a["pos_v"], a["pos_s"][:system.n_internal]])
    return system, x0, J[np.ix_(order, order)], A, Jc[np.ix_(order, order)]


def test_linearisation_with_nishimura_and_damper_curves_has_the_linear_model_eigenvalues():
    """The Talgo set (restrained ends) with Nishimura air springs and inter-car damper curves:
    the linear model carries the Nishimura springs' linearisation (raildyn.model.laws.
    nishimura_maxwell: a spring in parallel with a Maxwell element, internal states) and the
    curves' slopes at 0; the kernel keeps the springs' own internal states (the branch
    deflections x_r, the Talgo kernel's), so the two state vectors differ by a linear map and
    the Jacobian at the static equilibrium (Joly/Kalker contact, central differences) has the
    eigenvalues of the linear state matrix A(V): each within 1e-6 of max(|λ|, 1) (k1 1 %
    larger moves one by more than 1e-4)."""
    raw = tomllib.loads((EXAMPLES / "talgo_like_5.toml").read_text())
    end = dict(condition="restrained", lateral_stiffness=2e6, lateral_damping=2e5,
               yaw_stiffness=5e7, yaw_damping=1e6)
    raw["rear_end"], raw["front_end"] = dict(end), dict(end)
    for sp in raw["suspensions"].values():
        sp["nishimura"] = {"k1": 1e5, "k2": 4e5, "k3": 2e5, "c": 3e4}
    raw.setdefault("nonlinear", {})["air_spring_model"] = "nishimura"
    ic = raw["intercar_types"]["standard"]
    ic["yaw_stiffness"] = ic["yaw_damping"] = 0.0
    ic["longitudinal_dampers"] = {"series_stiffness": 5e6, "lateral_offset": 1.2,
                                  "velocities": [0.0, 0.1, 1.0], "forces": [0.0, 2e4, 5e4]}
    train = parse(raw)
    model = assemble_talgo(train)
    n = train.n_rodales
    assert model.Ss.shape == (2 * n + n - 2,) * 2          # two per pair, one per joint
    system = TopologySystem(model, straight_track(), V, contact="joly")
    x0 = static_equilibrium(system, 0.0)
    lam_k = np.linalg.eigvals(central_jacobian(system, 0.0, x0))
    lam_a = np.linalg.eigvals(state_matrix(model, V))
    assert lam_k.size == lam_a.size
    for lam in lam_a:
        assert np.min(np.abs(lam_k - lam)) < 1e-6 * max(abs(lam), 1.0), lam
    # the check can fail: k1 of the springs 1 % larger moves some eigenvalue by far more
    for sp in raw["suspensions"].values():
        sp["nishimura"]["k1"] *= 1.01
    lam_p = np.linalg.eigvals(state_matrix(assemble_talgo(parse(raw)), V))
    assert max(np.min(np.abs(lam_k - lam)) / max(abs(lam), 1.0) for lam in lam_p) > 1e-4


@pytest.mark.parametrize("which", ["talgo", "talgo gravity roll", "bogie car", "jakobs"])
def test_linearisation_on_straight_track_is_the_linear_model(which):
    """With Joly's geometry and Kalker's linear law the Jacobian of the kernel's right-hand
    side at the static equilibrium equals the linear state matrix A(V) of the same model
    (central differences, h = 1e-7): the Talgo set (restrained ends) and a conventional car on
    two bogies with solid wheelsets, series yaw and lateral dampers; the Talgo set with the
    carbodies' gravitational roll stiffness −m g h ([model] carbody_gravity_roll, carried as a
    linear element on the carbody roll); two carbodies articulated above a shared bogie (a
    Jakobs unit: a joint constraint between carbodies, the front car's lateral and vertical
    from the rear car's). The system's own forward
    -difference Jacobian (coloured, within its band) agrees too."""
    # (the Jakobs unit without its series dampers: with them, see
    # test_series_dampers_carry_no_static_load)
    model = {"bogie car": bogie_car, "jakobs": lambda: jakobs_pair(dampers=False)}.get(
        which, lambda: assemble_talgo(talgo_train(gravity_roll=which.endswith("roll"))))()
    system, _, J, A, Jc = _linearisation_error(model)
    if which.endswith("roll"):      # the term is there: A differs from the option off
        A_off = state_matrix(assemble_talgo(talgo_train()), V)
        assert np.max(np.abs(A - A_off)) > 100 * np.max(np.abs(J - A))
    assert J.shape == A.shape
    err = np.abs(J - A)
    assert np.max(err) < 1e-6 * np.max(np.abs(A))
    band = ~np.isnan(Jc)
    assert band.sum() >= 0.3 * band.size and np.all(np.diag(band))
    assert np.max(np.abs(Jc - J)[band]) < 1e-5 * np.max(np.abs(A))
    if which == "bogie car":
        # the test can fail: the creep damping and the series dampers are in A
        assert system.n_internal == 6
        assert np.max(np.abs(state_matrix(model, 2 * V) - A)) > 1e3 * np.max(err)


def _perturbed_equilibrium(system, seed=3):
    """The static equilibrium with every position and rate moved by up to 0.1 mm (mm/s):
    non-zero creepages on every wheel."""
    x0 = static_equilibrium(system, 0.0)
    return x0 + 1e-4 * np.random.default_rng(seed).uniform(-1.0, 1.0, x0.shape)


def test_creep_law_per_wheel():
    """[nonlinear.creep_laws] gives wheels their own creep law. Naming every wheel gives the
    forces of one law for all; switching one wheel's law off zeroes that wheel's creep
    forces, changes its partner's (the normal forces balance both) and leaves every other
    contact body's forces unchanged, at the same state (to the normal-force iteration's
    1e-14, started from each system's previous call)."""
    model = bogie_car()
    nlp = model.description.nonlinear
    every = TopologySystem(model, straight_track(), V, creep_law="polach")
    x = _perturbed_equilibrium(every)

    def system(*pairs):
        return TopologySystem(model, straight_track(), V,
                              nonlinear=dataclasses.replace(nlp, creep_laws=pairs))
    named = system(("wheelset *", "polach"))
    assert named.wheel_creep_laws == (("polach", "polach"),) * 4
    xd_every, w_every, _, _ = every.diagnostics(0.0, x)
    xd_named, w_named, _, _ = named.diagnostics(0.0, x)
    np.testing.assert_allclose(xd_named, xd_every, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(w_named, w_every, rtol=1e-9, atol=1e-12)

    # a later key overrides an earlier one; the default (shen-hedrick-elkins) is not used
    mixed = system(("wheelset *", "polach"), ("wheelset 2.left", "none"))
    assert mixed.wheel_creep_laws[1] == ("none", "polach")
    _, w, _, _ = mixed.diagnostics(0.0, x)
    X, T, M = 7, 8, 9
    assert np.all(w[1, 0, [X, T, M]] == 0.0)
    assert np.all(np.abs(w_every[1, :, T]) > 1.0)          # N: the creepages are not zero
    assert abs(w[1, 1, T] - w_every[1, 1, T]) > 1e-3 * abs(w_every[1, 1, T])
    np.testing.assert_allclose(w[[0, 2, 3]], w_every[[0, 2, 3]], rtol=1e-9, atol=1e-12)


def test_creep_law_per_wheel_refused_where_it_cannot_apply():
    """A key that names no wheel, an unknown law, and per-wheel laws on the Talgo kernel
    are each refused naming the field."""
    model = bogie_car()
    nlp = model.description.nonlinear
    with pytest.raises(InputError, match=r'nonlinear\.creep_laws\."bogie 1".*names no wheel.*'
                                         r"'wheelset 1'"):
        TopologySystem(model, straight_track(), V,
                       nonlinear=dataclasses.replace(nlp, creep_laws=(("bogie 1", "polach"),)))
    raw = tomllib.loads((EXAMPLES / "talgo_like_5.toml").read_text())
    raw.setdefault("nonlinear", {})["creep_laws"] = {"rodal 1": "coulomb"}
    with pytest.raises(InputError, match=r'nonlinear\.creep_laws\."rodal 1".*got \'coulomb\''):
        parse(raw)
    raw["nonlinear"]["creep_laws"] = {"rodal 1": "none"}
    train = parse(raw)
    assert train.nonlinear.creep_laws == (("rodal 1", "none"),)
    from raildyn.simulation import NonlinearSystem
    with pytest.raises(InputError, match=r"creep_laws.*topology kernel only"):
        NonlinearSystem(train, straight_track(), V)
    system = TopologySystem(assemble_talgo(train), straight_track(), V)
    assert system.contact_bodies[0] == "rodal 1"
    assert system.wheel_creep_laws[0] == ("none", "none")
    assert set(system.wheel_creep_laws[1]) == {"shen-hedrick-elkins"}


@pytest.mark.parametrize("which", ["talgo", "bogie car", "jakobs"])
def test_static_wheel_loads_sum_to_the_weight(which):
    """In the kernel's static equilibrium (tabulated contact) the wheels' vertical forces sum to
    the train's weight and equal the linear model's static axle loads (rail reactions)."""
    model = {"talgo": lambda: assemble_talgo(talgo_train()), "bogie car": bogie_car,
             "jakobs": lambda: jakobs_pair(dampers=False)}[which]()
    system = TopologySystem(model, straight_track(), V)
    x0 = static_equilibrium(system, 0.0)
    _, wheels, _, _ = system.diagnostics(0.0, x0)
    weight = 9.81 * sum(b.mass for b in model.reduction.topology.bodies)
    Q = wheels[:, :, 0]
    assert Q.sum() == pytest.approx(weight, rel=1e-9)
    np.testing.assert_allclose(Q.sum(axis=1), model.axle_loads, rtol=2e-3)


def test_series_dampers_carry_no_static_load():
    """In a static equilibrium a series damper has relaxed: its stroke takes the deflection
    and it carries no force. In the Jakobs unit the two carbodies pitch statically (the shared
    bogie sinks more), which deflects the yaw dampers along x (d_x = χ p_z), so the static
    wheel loads depend on it: the kernel's equilibrium loads equal the linear static solution
    with the series elements left out, and differ by more than 1 % from the solution with
    each series stiffness counted as a static spring (which is what
    raildyn.model.builders.static_wheel_loads did when this was written: docs/findings.md).
    With the linear model's contact elements built at the relaxed loads, the kernel's
    Jacobian is its state matrix."""
    from raildyn.model.builders import body_elements, static_wheel_loads
    from raildyn.model.kinds import build_elements
    from raildyn.model.linear_model import finish_model
    model = jakobs_pair()
    red = model.reduction
    system = TopologySystem(model, straight_track(), V, contact="joly")
    x0 = static_equilibrium(system, 0.0)
    q, _, s = system.unpack(x0)
    assert np.max(np.abs(q[[model.coordinate_names.index(f"car {k} pitch") for k in (1, 2)]])
                  ) > 1e-3                                      # the cars pitch: the test bites
    assert np.max(np.abs(s)) > 1e-4                                 # strokes took the deflection
    Q = system.diagnostics(0.0, x0)[1][:, :, 0].sum(axis=1)
    others = [e for e in model.elements if e.kind != "contact"]
    relaxed = [dataclasses.replace(e, series_stiffness=None, series_damping=None)
               for e in others]
    springs = [dataclasses.replace(e, stiffness=np.diag(e.series_stiffness),
                                   series_stiffness=None, series_damping=None)
               if e.series_stiffness is not None else e for e in others]
    loads = static_wheel_loads(red, relaxed, 9.81)
    np.testing.assert_allclose(Q, loads, rtol=1e-9)
    np.testing.assert_allclose(model.axle_loads, loads, rtol=1e-9)   # the builders' loads now
    as_springs = static_wheel_loads(red, springs, 9.81)
    assert np.max(np.abs(as_springs - loads) / loads) > 0.01
    con, geo = model.description.contact, model.geometry
    ctx = BuildContext(red, con, geo, loads, (True,) * 6)
    elements = body_elements(red) + build_elements(red.topology.connections, ctx)
    A = state_matrix(finish_model(model.description, red.names, elements, loads, geo,
                                  reduction=red), V)
    a = system.arrays
    order = np.concatenate([a["pos_q"], a["pos_v"], a["pos_s"][:system.n_internal]])
    J = central_jacobian(system, 0.0, x0)[np.ix_(order, order)]
    assert np.max(np.abs(J - A)) < 1e-6 * np.max(np.abs(A))


@pytest.mark.parametrize("which", ["talgo", "bogie car", "jakobs"])
def test_energy_is_conserved_without_damping_and_creep(which):
    """Damping off and the creep law "none" (no tangential forces): kinetic + elastic +
    gravitational energy stays constant (tabulated contact, gyroscopic and normal forces do no
    work) to the integrator tolerance over a 2 s free vibration."""
    model = {"talgo": lambda: assemble_talgo(talgo_train(damping=0.0)),
             "bogie car": lambda: bogie_car(damping=0.0, dampers=False),
             "jakobs": lambda: jakobs_pair(damping=0.0, dampers=False)}[which]()
    system = TopologySystem(model, straight_track(), V, creep_law="none")
    x0 = static_equilibrium(system, 0.0)
    q, v, s = system.unpack(x0)
    rng = np.random.default_rng(3)
    v = v + rng.normal(scale=0.02, size=v.shape)
    x1 = system.pack(q, v, s)
    E0 = system.mechanical_energy(x1)
    kinetic = 0.5 * v @ system.mass_matrix(q) @ v
    run = integrate(system, x1, 2.0, rtol=1e-10, atol=1e-12, output_rate=50.0,
                    backend="sksundae", events=dict(lift_off=False, nadal_duration=None))
    assert run["status"] == "completed", run["message"]
    E = np.array([system.mechanical_energy(x) for x in run["x"]])
    drift = np.max(np.abs(E - E0))
    assert drift < 1e-6 * kinetic
    # the test can fail: with the dampers back the energy drops by a visible fraction
    if which == "talgo":
        damped = TopologySystem(assemble_talgo(talgo_train(damping=1.0)), straight_track(), V,
                                creep_law="none")
        r2 = integrate(damped, x1, 0.5, rtol=1e-8, backend="sksundae",
                       events=dict(lift_off=False, nadal_duration=None))
        assert E0 - damped.mechanical_energy(r2["x"][-1]) > 0.1 * kinetic


def test_refusals_name_the_option():
    """Inputs the kernel does not cover are refused with the option named."""
    model = assemble_talgo(talgo_train())
    with pytest.raises(InputError, match="irregularities"):
        TopologySystem(model, straight_track(), V, irregularities=object())
    with pytest.raises(InputError, match="contact"):
        TopologySystem(model, straight_track(), V, contact="elastic")
    # irregularities that do not cover the running gears are refused (a kink is taken:
    # tests/validation/test_topology_kernel_inputs.py)
    from raildyn.track.irregularities import Irregularities
    s = np.arange(100.0, 500.0, 0.5)
    short = Irregularities(s, 0 * s, 0 * s, 0 * s, 0 * s, "short")
    with pytest.raises(InputError, match="irregularities.distance"):
        TopologySystem(model, straight_track(), V, irregularities=short)
    raw = tomllib.loads((EXAMPLES / "talgo_like_5.toml").read_text())
    ic = raw["intercar_types"]["standard"]
    for key in ("yaw_stiffness", "yaw_damping"):
        ic.pop(key)
    ic["longitudinal_dampers"] = dict(series_stiffness=5e6, lateral_offset=1.2,
                                      velocities=[0.0, 0.1, 0.3], forces=[0.0, 2e4, 2.5e4])
    curved = parse(raw)
    # a damper curve is on the kernel now (tests/validation/test_topology_kernel_vs_talgo.py);
    # one whose forces do not increase strictly is refused by name, as by the Talgo kernel
    ic["longitudinal_dampers"]["forces"] = [0.0, 2e4, 2e4]
    with pytest.raises(InputError, match="longitudinal_dampers.forces"):
        assemble_talgo(parse(raw))
    # Nishimura asked of a model built with linear air springs
    nish = dataclasses.replace(curved.nonlinear, air_spring_model="nishimura")
    with pytest.raises(InputError, match="air_spring_model"):
        TopologySystem(model, straight_track(), V, nonlinear=nish)
    # a description without the Talgo train's fields: the data are asked for by name
    car = bogie_car()
    bare = dataclasses.replace(car, description=SimpleNamespace(nonlinear=NonlinearData()))
    with pytest.raises(InputError, match="linear_contact"):
        TopologySystem(bare, straight_track(), V)
    con = car.description.contact
    with pytest.raises(InputError, match="gravity"):
        TopologySystem(bare, straight_track(), V, linear_contact=con)
    ok = TopologySystem(bare, straight_track(), V, linear_contact=con, gravity=9.81)
    assert ok.data.gravity == 9.81 and ok.contact_bodies[0] == "wheelset 1"
    from raildyn.model.assembly import assemble
    with pytest.raises(InputError, match="reduction"):
        TopologySystem(dataclasses.replace(assemble(talgo_train()), reduction=None),
                       straight_track(), V)


def test_direct_cvode_backend_gives_the_scikit_sundae_run():
    """The direct CVODE backend (compiled callbacks on the kernel's structure,
    raildyn.simulation.topology_direct) and scikit-sundae's Python path integrate the same
    system to the same states within the tolerances (the bogie car entering the R1500
    transition at 40 m/s, 2 s); the direct run reports CVODE's counters."""
    track = load_track(EXAMPLES / "curve_R1500.toml")
    system = TopologySystem(bogie_car(), track, 40.0, rear_position=170.0)
    x0 = static_equilibrium(system, 0.0)
    a = integrate(system, x0, 2.0, backend="direct")
    b = integrate(system, x0, 2.0, backend="sksundae")
    assert a["backend"] == "cvode-direct" and a["solver_stats"]["steps"] > 10
    assert a["status"] == b["status"] == "completed"
    u_a, u_b = a["rodal"][:, :, 4], b["rodal"][:, :, 4]
    assert np.max(np.abs(u_a)) > 1e-3                      # it moved: into the transition
    assert np.max(np.abs(u_a - u_b)) < 2e-5
    np.testing.assert_allclose(a["wheel"][:, :, :, 0], b["wheel"][:, :, :, 0], rtol=1e-3)


def test_stop_events_are_declared_by_the_system():
    """The integrator checks the events the system declares, in order: the default contact
    and body-divergence events, and one added by the caller (here: a carbody lateral
    displacement threshold) stops the run with its own kind and message."""
    from raildyn.simulation.topology_system import StopEvent
    system = TopologySystem(assemble_talgo(talgo_train()), straight_track(), V)
    assert [e.name for e in system.stop_events] == ["contact", "body_divergence"]
    x0 = static_equilibrium(system, 0.0)
    q, v, s = system.unpack(x0)
    v = v.copy()
    v[system.model.coordinate_names.index("y3")] = 0.05        # a lateral kick at E_3
    car = system.reduction.index[("car 2", "y")]

    def car_moved(sys_, x, wheel, body, ev, state, dt, t):
        y = sys_.body_dofs(x)[car]
        return ("car_lateral", f"car 2 moved {y * 1e3:.2f} mm") if abs(y) > 5e-4 else None
    system.stop_events = system.stop_events + (StopEvent("car lateral", car_moved),)
    run = integrate(system, system.pack(q, v, s), 1.0, backend="sksundae")
    assert run["status"] == "car_lateral" and "car 2 moved" in run["message"]
    assert 0.0 < run["t"][-1] < 1.0
    # the contact event names the contact body (a wheelset), not a Talgo rodal number
    system = TopologySystem(bogie_car(), straight_track(), V)
    x0 = static_equilibrium(system, 0.0)
    q, v, s = system.unpack(x0)
    v = v.copy()
    v[system.model.coordinate_names.index("wheelset 1 y")] = 0.05
    run = integrate(system, system.pack(q, v, s), 1.0, backend="sksundae",
                    events=dict(divergence_limit=1e-4))
    assert run["status"] == "divergence", run["message"]
    assert "wheelset 1: lateral displacement" in run["message"]
    assert "rodal" not in run["message"]


def test_structure_and_direct_callbacks_load_from_numba_cache():
    """A second process builds the kernel structure and runs the direct CVODE backend from
    numba's on-disk cache: the structure's constructor and the two callbacks are loaded, not
    compiled (they were compiled anew in every process, ~17 s on the 13-car set between
    power cars, before the structure had one static type)."""
    import subprocess
    import sys
    import textwrap
    examples = Path(__file__).resolve().parents[2] / "examples"
    code = textwrap.dedent(f"""
        import raildyn
        from raildyn.simulation import topology_direct as td, topology_kernel as tk
        sim = raildyn.simulate({str(examples / "talgo_like_5.toml")!r},
                               {str(examples / "curve_R1500.toml")!r}, speed=30.0, t_end=0.05,
                               kernel="topology", contact="joly")
        assert sim.dataset.attrs["integrator_backend"] == "cvode-direct"
        rhs, jac = td.callbacks()
        stats = tk._new_struct.stats
        print(sum(stats.cache_hits.values()), sum(stats.cache_misses.values()),
              rhs.cache_hits, jac.cache_hits)
    """)
    counts = []
    for _ in range(2):      # the first run fills the cache if this checkout's is empty
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        counts.append([int(v) for v in proc.stdout.split()[-4:]])
    hits, misses, rhs_hits, jac_hits = counts[1]
    assert (hits, misses, rhs_hits, jac_hits) == (1, 0, 1, 1), counts


def test_kernels_compile_one_force_pass():
    """numba compiles a function once per literal argument of a call site in compiled code:
    the kernels' own calls of their force passes and right-hand sides pass no constants (they
    passed 0, -1, 1 and False, and a new machine compiled the topology kernel's _forces six
    times, its rhs three and the Talgo kernel's _forces four); and the Python side hands
    the kernel a writeable C-contiguous state (a read-only one compiled them once more)."""
    import ast
    import inspect
    from raildyn.simulation import nonlinear as nl
    from raildyn.simulation.topology_system import _state
    calls = 0
    for module in (tk, nl):
        for node in ast.walk(ast.parse(inspect.getsource(module))):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                    and node.func.id in ("_forces", "rhs", "rhs_core")):
                calls += 1
                consts = [ast.unparse(a) for a in node.args
                          if isinstance(a, ast.Constant)
                          or (isinstance(a, ast.UnaryOp) and isinstance(a.operand, ast.Constant))]
                assert not consts, f"{module.__name__}: {ast.unparse(node)[:80]} passes {consts}"
    assert calls >= 8          # rhs, jacobian (2), diagnostics_pass; rhs_core, record, jac (2)
    x = np.arange(4.0)
    assert _state(x) is x
    ro = x.copy()
    ro.setflags(write=False)
    for bad in (ro, x[::2], x.astype(np.float32), [0.0, 1.0]):
        y = _state(bad)
        assert y.flags.writeable and y.flags.c_contiguous and y.dtype == np.float64
        np.testing.assert_array_equal(y, np.asarray(bad, float))
