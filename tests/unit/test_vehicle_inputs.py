"""Bad consist descriptions: each a clear InputError naming the field, the value and what is
allowed — never a traceback (docs/vehicles.md)."""

import copy

import numpy as np
import pytest

import raildyn
from raildyn.errors import InputError
from raildyn.model.topology import Body, Connection, Marker, Topology, eliminate
from raildyn.spec.schema import read_toml
from raildyn.spec.vehicles import parse

from ..conftest import EXAMPLES


@pytest.fixture(scope="module")
def cooper():
    return read_toml(EXAMPLES / "cooperrider_car.toml")


@pytest.fixture(scope="module")
def tgv():
    return read_toml(EXAMPLES / "tgv_like.toml")


def _raises(data, path, *words):
    with pytest.raises(InputError) as exc:
        raildyn.assemble(parse(copy.deepcopy(data)))
    assert exc.value.path == path, str(exc.value)
    for w in words:
        assert w in str(exc.value), str(exc.value)
    return exc.value


def _with(data, dotted, value):
    d = copy.deepcopy(data)
    node = d
    keys = dotted.split(".")
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    if value is None:
        node.pop(keys[-1])
    else:
        node[keys[-1]] = value
    return d


def test_examples_load(cooper, tgv):
    assert raildyn.assemble(parse(cooper)).ndof == 23
    assert raildyn.assemble(parse(tgv)).ndof > 100


def test_talgo_files_load_unchanged():
    t = raildyn.load(EXAMPLES / "talgo_like_13.toml")
    assert type(t).__name__ == "Train"
    assert raildyn.assemble(t).ndof == 55


def test_unknown_type_names_list_the_defined_ones(cooper):
    _raises(_with(cooper, "vehicle_types.cooperrider.bogie", "Y25"),
            "vehicle_types.cooperrider.bogie", "'Y25'", "cooperrider")
    _raises(_with(cooper, "bogie_types.cooperrider.wheelset", "none"),
            "bogie_types.cooperrider.wheelset", "'none'")
    _raises(_with(cooper, "consist", ["cooperrider", "loco"]), "consist[1]", "'loco'")


@pytest.mark.parametrize("n", [0, 1, 3, 1.5])
def test_bogie_has_two_wheelsets(cooper, n):
    _raises(_with(cooper, "bogie_types.cooperrider.n_wheelsets", n),
            "bogie_types.cooperrider.n_wheelsets", f"got {n!r}; expected the integer 2")


def test_consist_nonlinear_fields_are_checked(cooper):
    _raises(_with(cooper, "nonlinear.wheel_profile", "nosuchprofile.prw"),
            "nonlinear.wheel_profile", "'nosuchprofile.prw'", "S1002, UIC60")
    _raises(_with(cooper, "nonlinear.creep_law", "magic"), "nonlinear.creep_law", "'magic'",
            "kalker-linear")


def test_carbody_without_running_gear(cooper):
    _raises(_with(cooper, "vehicle_types.cooperrider.bogie_spacing", None),
            "vehicle_types.cooperrider.bogie_spacing", "missing;", "no running gear")
    _raises(_with(cooper, "vehicle_types.cooperrider.bogie_spacing", 0.0),
            "vehicle_types.cooperrider.bogie_spacing", "got 0.0;", "no running gear")
    _raises(_with(cooper, "vehicle_types.cooperrider.bogie", None),
            "vehicle_types.cooperrider.bogie", "missing")
    # bogies beyond the carbody's length
    _raises(_with(cooper, "vehicle_types.cooperrider.bogie_spacing", 25.0),
            "vehicle_types.cooperrider.bogie_spacing", "beyond the carbody length")


def test_jakobs_counts(tgv):
    _raises(_with(tgv, "vehicle_types.trailers.bogies", ["jakobs*8"]),
            "vehicle_types.trailers.bogies", "8 bogies for 8 carbodies", "9")
    _raises(_with(tgv, "vehicle_types.trailers.bogies", ["jakobs*10"]),
            "vehicle_types.trailers.bogies", "10 bogies")


def test_negative_clearance(tgv):
    d = _with(tgv, "secondary_types.air.bump_stop", {"clearance": -0.01, "stiffness": 1e6,
                                                     "height": 0.9})
    _raises(d, "secondary_types.air.bump_stop.clearance", "-0.01", ">= 0")


def test_couplings_count_and_names(tgv):
    _raises(_with(tgv, "couplings", ["drawbar"]), "couplings", "need 2")
    _raises(_with(tgv, "couplings", ["drawbar", "screw"]), "couplings[1]", "'screw'")


def test_power_car_end_must_be_free():
    d = read_toml(EXAMPLES / "talgo_like_13_power_heads.toml")
    d["front_end"] = {"condition": "restrained", "lateral_stiffness": 1e6}
    _raises(d, "front_end.condition", "coupled")


def _element(**kw):
    e = dict(name="extra", kind="spring_damper", body_a="car 1", marker_a="rear coupling",
             body_b="bogie 1", marker_b="bogie 1 spring left", params={"ky": 1e5})
    e.update(kw)
    return e


def test_extra_elements_are_checked(cooper):
    ok = _with(cooper, "elements", [_element()])
    base = raildyn.assemble(parse(cooper))
    m = raildyn.assemble(parse(ok))
    assert not np.allclose(m.K, base.K)
    _raises(_with(cooper, "elements", [_element(body_b="bogie 7")]), "elements[0].body_b",
            "'bogie 7'", "'bogie 1'")
    _raises(_with(cooper, "elements", [_element(marker_a="roof")]), "elements[0].marker_a",
            "'roof'", "'rear coupling'")
    _raises(_with(cooper, "elements", [_element(body_b="car 1", marker_b="front coupling")]),
            "elements[0].body_b", "same body")
    _raises(_with(cooper, "elements", [_element(kind="magic")]), "elements[0].kind",
            "spring_damper")
    _raises(_with(cooper, "elements", [_element(params={"kq": 1.0})]),
            "elements[0].params.kq", "unknown parameter")
    _raises(_with(cooper, "elements", [_element(params={"ky": -1.0})]),
            "elements[0].params.ky", "-1.0")


def test_topology_names_unknown_bodies_and_self_connections():
    a = Body("a", "car", 1000.0, (1.0, 1.0, 1.0), markers=(Marker("p"),))
    b = Body("b", "car", 1000.0, (1.0, 1.0, 1.0), markers=(Marker("p"),))
    for conn, path in ((Connection("k", "spring_damper", "a", "p", "c", "p"), "k.body_b"),
                       (Connection("k", "spring_damper", "a", "p", "a", "p"), "k")):
        with pytest.raises(InputError) as exc:
            eliminate(Topology((a, b), (conn,), (), (), 0), 0.75)
        assert exc.value.path == path


def test_cli_prints_one_line(capsys):
    from raildyn.cli import main
    rc = main(["modes", str(EXAMPLES / "cooperrider_car.toml"), "--speed", "30",
               "--set", "bogie_types.cooperrider.n_wheelsets=0"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and "bogie_types.cooperrider.n_wheelsets" in err
    assert "Traceback" not in err


def test_field_reference_in_the_docs_is_the_schema():
    from raildyn.spec.schema import field_reference
    from raildyn.spec.vehicles import CONSIST_SCHEMA
    text = (EXAMPLES.parent / "docs" / "vehicles.md").read_text()
    for path, unit, allowed, doc in field_reference(CONSIST_SCHEMA):
        if path.startswith(("contact.", "model.")):
            continue
        assert f"| `{path}` | {unit} | {allowed} | {doc} |" in text, path


def test_fields_of_another_kind_are_refused(cooper, tgv):
    _raises(_with(cooper, "vehicle_types.cooperrider.carbodies", ["cooperrider*2"]),
            "vehicle_types.cooperrider.carbodies", "does not apply to a 'bogie_car'")
    _raises(_with(tgv, "vehicle_types.trailers.bogie_spacing", 10.0),
            "vehicle_types.trailers.bogie_spacing", "does not apply to a 'jakobs_set'")
    d = read_toml(EXAMPLES / "talgo_like_13_power_heads.toml")
    _raises(_with(d, "vehicle_types.talgo.bogie", "motor"), "vehicle_types.talgo.bogie",
            "top-level composition")


def test_too_large_a_consist_is_refused_up_front(cooper):
    d = _with(cooper, "consist", ["cooperrider*200"])
    d["couplings"] = ["c"] * 199
    d["couplers"] = {"c": {"kx": 1e7}}
    _raises(d, "consist", "4600 independent coordinates")


def test_coordinate_count_estimate_is_exact(cooper, tgv):
    from raildyn.spec.vehicles import _coordinates
    for data in (cooper, tgv, read_toml(EXAMPLES / "talgo_like_13_power_heads.toml")):
        desc = parse(copy.deepcopy(data))
        assert sum(_coordinates(v) for v in desc.vehicles) == raildyn.assemble(desc).ndof
