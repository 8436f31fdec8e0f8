"""Peer check: raildyn's suspension modes against Exudyn's, built from the same parameters.

The raildyn side is its topology → element registry → assembly chain; the Exudyn side is built
from the topology's bodies and connections by :mod:`tests.peer.from_raildyn` (element
parameters only, never raildyn's matrices). Tolerance 0.5 % (issue vehicle-topology); the two
are independent writings of the same linear multibody model, so they agree to round-off.
"""

import numpy as np
import pytest

pytest.importorskip("exudyn")

from raildyn.model.builders import model_from_topology  # noqa: E402
from raildyn.model.kinds import check_params  # noqa: E402
from raildyn.model.topology import (BODY_DOFS, Body, Connection, Coordinate, Marker,  # noqa: E402
                                    Topology, spherical_joint)

from .exudyn_model import exudyn_modes  # noqa: E402
from .from_raildyn import neutral_description, raildyn_undamped_frequencies  # noqa: E402


class _NoContact:
    e0 = 0.75


def _articulated_pair():
    """Two carbodies on springs to the ground, articulated at one point below the first's
    centre of mass (off its axis, so roll, pitch and yaw all couple)."""
    a = Body("a", "carbody", 1000.0, (100.0, 200.0, 300.0), x=0.0, height=1.0,
             markers=(Marker("p", 2.0, 0.0, -0.3), Marker("s1", -2.0, 0.8, -0.5),
                      Marker("s2", -2.0, -0.8, -0.5)))
    b = Body("b", "carbody", 800.0, (80.0, 150.0, 160.0), x=4.0, height=0.7,
             markers=(Marker("p", -2.0, 0.0, 0.0), Marker("s1", 2.0, 0.8, -0.2),
                      Marker("s2", 2.0, -0.8, -0.2)))
    sp = check_params("spring_damper", {"kx": 3e5, "ky": 2e5, "kz": 5e5}, "s")
    conns = [Connection(f"{body.name} {m}", "spring_damper", body.name, m, "track", station=0,
                        params=sp) for body in (a, b) for m in ("s1", "s2")]
    coords = ([Coordinate(f"a.{d}", ((("a", d), 1.0),)) for d in BODY_DOFS]
              + [Coordinate(f"b.{d}", ((("b", d), 1.0),)) for d in ("roll", "pitch", "yaw")])
    return Topology((a, b), tuple(conns), spherical_joint("art", a, "p", b, "p"),
                    tuple(coords), 1)


def test_articulated_pair_matches_exudyn():
    topo = _articulated_pair()
    model = model_from_topology(None, topo, contact=_NoContact, geometry=None, solid=(False,),
                                gravity=9.81, loads=(1.0,))
    ours = raildyn_undamped_frequencies(model)
    theirs, _ = exudyn_modes(*neutral_description(topo))
    assert ours.size == theirs.size == 8
    np.testing.assert_allclose(ours, theirs, rtol=5e-3)
    np.testing.assert_allclose(ours, theirs, rtol=1e-9)     # in fact to round-off


# --- the vehicles of the issue: wheels held by stiff springs (contact replaced) -------------

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[2] / "examples"
HELD_K = 5.0e8      # N/m per wheel laterally and vertically: a stiff hold, not a rigid one


def _held_model(description):
    import raildyn
    from raildyn.model.builders import hold_wheels
    model = raildyn.assemble(description)
    c = description.contact
    topo = hold_wheels(model.reduction.topology, HELD_K, HELD_K, c.e0, c.r0)
    held = model_from_topology(description, topo, contact=c, geometry=model.geometry,
                               solid=tuple(w == "solid" for w in description.station_wheels),
                               gravity=description.options.gravity)
    return topo, held


def _suspension_modes(topo, model, f_max=30.0):
    ours = raildyn_undamped_frequencies(model)
    theirs, _ = exudyn_modes(*neutral_description(topo))
    assert ours.size == theirs.size
    keep = ours < f_max             # the suspension modes (the held wheels' lie above 50 Hz)
    return ours[keep], theirs[keep]


def test_conventional_car_suspension_modes_match_exudyn():
    """The Cooperrider car (carbody, two bogies, four solid wheelsets; DYTSI's parameters)
    on held wheels: every suspension mode below 30 Hz within 0.5 %."""
    import raildyn
    topo, model = _held_model(raildyn.load(EXAMPLES / "cooperrider_car.toml"))
    ours, theirs = _suspension_modes(topo, model)
    assert ours.size >= 14
    np.testing.assert_allclose(ours, theirs, rtol=5e-3)


def test_three_car_jakobs_set_suspension_modes_match_exudyn():
    """Three carbodies of the TGV-like set on four Jakobs bogies, articulated above the shared
    bogies (joints on y and z), wheels held: every suspension mode below 30 Hz within 0.5 %."""
    import copy

    from raildyn.spec.schema import read_toml
    from raildyn.spec.vehicles import parse
    raw = copy.deepcopy(read_toml(EXAMPLES / "tgv_like.toml"))
    raw["consist"], raw["couplings"] = ["trailers"], []
    raw["vehicle_types"]["trailers"]["carbodies"] = ["trailer*3"]
    raw["vehicle_types"]["trailers"]["bogies"] = ["jakobs*4"]
    topo, model = _held_model(parse(raw))
    assert sum(b.kind == "car" for b in topo.bodies) == 3
    assert sum(c.joint is not None for c in topo.constraints) == 4      # 2 joints × (y, z)
    ours, theirs = _suspension_modes(topo, model)
    assert ours.size >= 20
    np.testing.assert_allclose(ours, theirs, rtol=5e-3)
