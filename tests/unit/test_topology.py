"""The topology layer alone: marker kinematics, constraint elimination, element kinds, errors."""

import numpy as np
import pytest

from raildyn.errors import InputError, ModelError
from raildyn.model.kinds import KINDS, BuildContext, build_elements, check_params
from raildyn.model.topology import (Body, Connection, Constraint, Coordinate, Marker, Topology,
                                    eliminate)


def _own(body, dofs=("y", "z", "roll", "pitch", "yaw")):
    return [Coordinate(f"{body}.{d}", (((body, d), 1.0),), "m" if d in "yz" else "rad")
            for d in dofs]


def _two_bodies(connections=(), constraints=(), coordinates=None):
    a = Body("a", "carbody", 1000.0, (100.0, 200.0, 300.0),
             markers=(Marker("p", 2.0, 0.5, -0.3), Marker("q", -2.0, 0.0, 0.0)))
    b = Body("b", "bogie", 500.0, (50.0, 60.0, 70.0),
             markers=(Marker("p", 0.0, 0.5, 0.4), Marker("q", 0.0, 0.0, 0.0)))
    coords = coordinates if coordinates is not None else _own("a") + _own("b")
    return Topology((a, b), tuple(connections), tuple(constraints), tuple(coords), 1)


def test_marker_rows_are_the_small_rotation_of_the_body():
    """d = (0, y, z) + θ × p for θ = (φ, χ, ψ): checked against the cross product."""
    red = eliminate(_two_bodies(), 0.75)
    rng = np.random.default_rng(1)
    q = rng.normal(size=len(red.names))
    y, z, phi, chi, psi = q[:5]
    J, _ = red.marker_rows("a", "p")
    p = np.array([2.0, 0.5, -0.3])
    expected = np.array([0.0, y, z]) + np.cross([phi, chi, psi], p)
    np.testing.assert_allclose(J @ q, expected, rtol=1e-14)


def test_spring_between_markers_gives_the_textbook_stiffness():
    """A vertical spring k at lateral offset c on body a (to the ground-held body b): bounce k,
    roll k c², coupling k c; lateral spring at height h: lateral k, roll k h², coupling −k h."""
    k = 1.0e6
    c = Connection("s", "spring_damper", "a", "p", "b", "p",
                   params=check_params("spring_damper", {"kz": k, "ky": k}, "s"))
    topo = _two_bodies([c])
    red = eliminate(topo, 0.75)
    (e,) = build_elements(topo.connections, BuildContext(red))
    K = e.project(e.stiffness)
    i = {n: j for j, n in enumerate(red.names)}
    assert K[i["a.z"], i["a.z"]] == pytest.approx(k)
    assert K[i["a.roll"], i["a.roll"]] == pytest.approx(k * 0.5 ** 2 + k * 0.3 ** 2)
    assert K[i["a.z"], i["a.roll"]] == pytest.approx(k * 0.5)
    assert K[i["a.y"], i["a.roll"]] == pytest.approx(k * 0.3)     # d_y = y − φ p_z, p_z = −0.3
    assert K[i["a.z"], i["b.z"]] == pytest.approx(-k)
    assert K[i["a.pitch"], i["a.pitch"]] == pytest.approx(k * 2.0 ** 2)


def test_spherical_joint_eliminates_one_bodys_point():
    """Body b's y, z expressed by body a's point p: the joint makes them one."""
    a_p_y = (("a", "y"), 1.0), (("a", "yaw"), 2.0), (("a", "roll"), 0.3)
    joint = Constraint("joint y", a_p_y + ((("b", "y"), -1.0),))
    coords = _own("a") + _own("b", ("z", "roll", "pitch", "yaw"))
    red = eliminate(_two_bodies(constraints=[joint], coordinates=coords), 0.75)
    row = red.row("b", "y")
    names = list(red.names)
    assert row[names.index("a.y")] == 1.0
    assert row[names.index("a.yaw")] == pytest.approx(2.0)
    assert row[names.index("a.roll")] == pytest.approx(0.3)


def test_undetermined_motion_is_named():
    coords = _own("a") + _own("b", ("z", "roll", "pitch", "yaw")) + [
        Coordinate("dup", ((("a", "y"), 2.0),))]
    with pytest.raises(ModelError, match=r"b\.y"):
        eliminate(_two_bodies(coordinates=coords), 0.75)


def test_count_mismatch_is_refused():
    with pytest.raises(ModelError, match="must add up"):
        eliminate(_two_bodies(coordinates=_own("a")), 0.75)


@pytest.mark.parametrize("conn, match", [
    (Connection("s", "spring_damper", "a", "p", "a", "q"), "to itself"),
    (Connection("s", "spring_damper", "x", "p", "b", "p"), "no body 'x'"),
    (Connection("s", "spring_damper", "a", "nowhere", "b", "p"), "no marker 'nowhere'"),
])
def test_bad_connections_name_the_problem(conn, match):
    with pytest.raises(InputError, match=match):
        eliminate(_two_bodies([conn]), 0.75)


def test_kind_parameters_are_validated_with_their_fields():
    with pytest.raises(InputError, match=r"s\.clearance.*-0\.001"):
        check_params("bump_stop", {"clearance": -1e-3, "stiffness": 1e6}, "s")
    with pytest.raises(InputError, match="unknown parameter"):
        check_params("spring_damper", {"kq": 1.0}, "s")
    with pytest.raises(InputError, match="expected one of"):
        check_params("no_such_kind", {}, "s")
    for kind in KINDS.values():     # every kind documents its law and its fields' units
        assert kind.doc and kind.law
        for f in kind.fields.values():
            assert f.doc


def test_bump_stop_inside_clearance_adds_nothing_linear_and_stiffness_at_zero_clearance():
    for clearance, expected in ((0.02, 0), (0.0, 1)):
        c = Connection("stop", "bump_stop", "a", "q", "b", "q", params=check_params(
            "bump_stop", {"clearance": clearance, "stiffness": 2e6}, "stop"))
        topo = _two_bodies([c])
        assert len(build_elements(topo.connections, BuildContext(eliminate(topo, 0.75)))) \
            == expected


def test_series_dampers_carry_no_static_load():
    """A body on two equal vertical springs at ±2 m: each station carries half its weight,
    whatever series (Maxwell) damper acts beside them — its damper relaxes statically."""
    from raildyn.model.builders import model_from_topology
    body = Body("a", "carbody", 1000.0, (100.0, 200.0, 300.0),
                markers=(Marker("r", -2.0, 0.0, 0.0), Marker("f", 2.0, 0.0, 0.0),
                         Marker("d", 1.0, 0.0, 0.0)))
    spring = check_params("spring_damper", {"kz": 1e6, "ky": 1e6}, "s")
    damper = check_params("series_damper", {"axis": "z", "series_stiffness": 5e6,
                                            "damping": 1e4}, "d")
    conns = [Connection("rear", "spring_damper", "a", "r", "track", station=0, params=spring),
             Connection("front", "spring_damper", "a", "f", "track", station=1, params=spring)]

    class _Contact:
        e0 = 0.75
    for extra in ([], [Connection("damper", "series_damper", "a", "d", "frame",
                                  params=damper)]):
        topo = Topology((body,), tuple(conns + extra), (), tuple(_own("a")), 2)
        model = model_from_topology(None, topo, contact=_Contact, geometry=None,
                                    solid=(False, False), gravity=10.0)
        np.testing.assert_allclose(model.axle_loads, [5000.0, 5000.0], rtol=1e-12)


def _system(topo):
    """Dense A (constraints then coordinates, over the dofs) and right-hand sides
    [[0, C_r], [I, 0]], written here from the topology independently of ``eliminate``."""
    index = topo.dof_index()
    nb, nc, n = len(index), len(topo.constraints), len(topo.coordinates)
    A = np.zeros((nb, nb))
    B = np.zeros((nb, n + topo.n_inputs))
    for i, eq in enumerate(list(topo.constraints) + list(topo.coordinates)):
        for key, coef in eq.terms:
            A[i, index[key]] += coef
    for i, c in enumerate(topo.constraints):
        if c.input_row is not None:
            B[i, n:] = c.input_row
    B[nc + np.arange(n), np.arange(n)] = 1.0
    return A, B


@pytest.mark.parametrize("cars", [30, 120])
def test_long_train_elimination_is_the_dense_solution_and_stays_local(cars):
    """A 120-car set (beyond the size solved at once: block windows along the train) gives
    T, T_r of the dense solve to round-off, and a body's row touches as many coordinates as
    in a 30-car set: the elimination's output grows linearly with the train."""
    from pathlib import Path

    from raildyn.model.builders.talgo import talgo_topology
    from raildyn.spec.train import load
    ex = Path(__file__).resolve().parents[2] / "examples" / "talgo_like_5.toml"
    train = load(ex, {"composition": f'["end", "intermediate*{cars - 2}", "end"]'})
    topo = talgo_topology(train)
    red = eliminate(topo, train.contact.e0)
    A, B = _system(topo)
    X = np.linalg.solve(A, B)
    n = len(topo.coordinates)
    np.testing.assert_allclose(red.T.toarray(), X[:, :n], rtol=0, atol=1e-13 * np.abs(X).max())
    np.testing.assert_allclose(red.T_r.toarray(), X[:, n:], rtol=0,
                               atol=1e-13 * np.abs(X).max())
    per_row = np.diff(red.T.indptr).max(), np.diff(red.T_r.indptr).max()
    assert per_row == (3, 2), per_row        # the same for 30 and 120 cars


def _chain(n_bodies, duplicate=False):
    """Bodies with a lateral dof only, coordinates y_0 and y_k − y_(k−1): every y_k is the
    sum of the coordinates up to k (T dense lower triangular: nothing local about it)."""
    bodies = tuple(Body(f"b{k}", "carbody", 1.0, (1.0, 1.0, 1.0), dofs=("y",), x=float(k))
                   for k in range(n_bodies))
    coords = [Coordinate("q0", ((("b0", "y"), 1.0),))] + [
        Coordinate(f"q{k}", (((f"b{k}", "y"), 1.0), ((f"b{k - 1}", "y"), -1.0)))
        for k in range(1, n_bodies)]
    if duplicate:                 # q5 twice, y_0 left free
        coords[0] = Coordinate("dup", (((("b5", "y"), 1.0)), (("b4", "y"), -1.0)))
    return Topology(bodies, (), (), tuple(coords), 0)


def test_a_non_local_solution_widens_the_window_until_the_check_holds():
    red = eliminate(_chain(450), 0.75)
    np.testing.assert_array_equal(red.T.toarray(), np.tril(np.ones((450, 450))))


def test_a_long_train_with_a_free_motion_is_refused():
    with pytest.raises(ModelError, match="do not determine"):
        eliminate(_chain(450, duplicate=True), 0.75)
