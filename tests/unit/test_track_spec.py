"""Track TOML validation: the example loads; malformed circuits are refused with the field named.

Rules under test are those of ``raildyn.track.spec`` (clothoids computed from neighbours, no
cant jumps, EN 13803-style cant gradient and cant rate limits).
"""

import math

import pytest

from raildyn.errors import InputError
from raildyn.track.spec import check_speed, check_train_fits, load_track

HEAD = """
gauge = 1.435
[rails]
profile = "UIC60"
inclination = "1/40"
"""

STRAIGHT = '[[segments]]\ntype = "straight"\nlength = {L}\n'
CLOTHOID = '[[segments]]\ntype = "clothoid"\nlength = {L}\n'
ARC = ('[[segments]]\ntype = "arc"\nlength = {L}\nradius = {R}\nhand = "{hand}"\n'
       'cant = {cant}\n')


def circuit(*segments, head=HEAD, extra=""):
    """TOML text: top-level ``extra`` keys, the rails table and the segments."""
    return extra + head + "".join(segments)


def good():
    return [STRAIGHT.format(L=200.0), CLOTHOID.format(L=120.0),
            ARC.format(L=400.0, R=1500.0, hand="left", cant=0.15),
            CLOTHOID.format(L=120.0), STRAIGHT.format(L=200.0)]


def load(tmp_path, text):
    p = tmp_path / "track.toml"
    p.write_text(text)
    return load_track(p)


def test_example_loads_with_resolved_clothoids(request):
    from pathlib import Path
    ex = Path(request.config.rootpath) / "examples" / "curve_R1500.toml"
    t = load_track(ex)
    assert [s.kind for s in t.segments] == ["straight", "clothoid", "arc", "clothoid",
                                            "straight"]
    assert t.length == pytest.approx(1040.0, rel=1e-15)
    entry = t.segments[1]
    # clothoid takes curvature and cant from its neighbours; left hand: outer rail is the right.
    assert entry.curvature_start == 0.0 and entry.curvature_end == pytest.approx(1 / 1500)
    assert entry.cross_level_end == pytest.approx(-0.150)
    assert t.segments[3].curvature_end == 0.0 and t.segments[3].cross_level_end == 0.0
    assert t.contact_distance == 1.5 and t.friction == 0.3
    assert t.rail_inclination_angle == pytest.approx(math.atan(1 / 40), rel=1e-15)


def test_default_contact_distance_is_gauge_plus_65mm(tmp_path):
    t = load(tmp_path, circuit(*good()))
    assert t.contact_distance == pytest.approx(1.500, rel=1e-15)
    assert t.friction is None and t.perturbation is None


MALFORMED = [
    # (description, toml text, path in message, words in message)
    ("negative length",
     circuit(STRAIGHT.format(L=-5.0)), "segments[0].length", "expected a number [m] > 0"),
    ("zero radius",
     circuit(STRAIGHT.format(L=100.0), CLOTHOID.format(L=100.0),
             ARC.format(L=100.0, R=0.0, hand="left", cant=0.1)),
     "segments[2].radius", "> 0"),
    ("cant above 0.2 m",
     circuit(STRAIGHT.format(L=100.0), CLOTHOID.format(L=150.0),
             ARC.format(L=100.0, R=1000.0, hand="right", cant=0.25)),
     "segments[2].cant", "<= 0.2"),
    ("canted arc straight after a straight",
     circuit(STRAIGHT.format(L=100.0), ARC.format(L=100.0, R=1000.0, hand="left", cant=0.1)),
     "segments[1]", "insert a clothoid"),
    ("canted arc straight into a straight",
     circuit(STRAIGHT.format(L=100.0), CLOTHOID.format(L=100.0),
             ARC.format(L=100.0, R=1000.0, hand="left", cant=0.1), STRAIGHT.format(L=50.0)),
     "segments[3]", "cross level jumps"),
    ("clothoid first",
     circuit(CLOTHOID.format(L=100.0), ARC.format(L=100.0, R=1000.0, hand="left", cant=0.0)),
     "segments[0].type", "cannot be the first or the last"),
    ("two clothoids in a row",
     circuit(STRAIGHT.format(L=100.0), CLOTHOID.format(L=60.0), CLOTHOID.format(L=60.0),
             ARC.format(L=100.0, R=1000.0, hand="left", cant=0.1)),
     "segments[2].type", "two clothoids in a row"),
    ("radius on a clothoid",
     circuit(STRAIGHT.format(L=100.0),
             '[[segments]]\ntype = "clothoid"\nlength = 80.0\nradius = 900.0\n',
             ARC.format(L=100.0, R=900.0, hand="left", cant=0.0)),
     "segments[1].radius", "takes its curvature and cant from its neighbours"),
    ("arc without hand",
     circuit(STRAIGHT.format(L=100.0),
             '[[segments]]\ntype = "arc"\nlength = 80.0\nradius = 900.0\ncant = 0.0\n'),
     "segments[1].hand", "missing"),
    ("cant gradient too steep",
     circuit(STRAIGHT.format(L=100.0), CLOTHOID.format(L=40.0),
             ARC.format(L=100.0, R=1000.0, hand="left", cant=0.15)),
     "segments[1].length", "at least 66.67 m"),
    ("unknown segment type",
     circuit('[[segments]]\ntype = "spiral"\nlength = 10.0\n'),
     "segments[0].type", "one of 'straight', 'clothoid', 'arc'"),
    ("typo in a key",
     circuit(STRAIGHT.format(L=100.0), '[[segments]]\ntype = "straight"\nlenght = 10.0\n'),
     "segments[1].lenght", "unknown key"),
    ("bad rail inclination",
     circuit(*good(), head=HEAD.replace('"1/40"', '"1/30"')),
     "rails.inclination", "'none', '1/20', '1/40'"),
    ("unknown rail profile",
     circuit(*good(), head=HEAD.replace('"UIC60"', '"UIC99"')),
     "rails.profile", "got 'UIC99': not a shipped profile name (S1002, UIC60) and no such file"),
    ("contact distance below gauge",
     circuit(*good(), extra="contact_distance = 1.40\n"),
     "contact_distance", "must exceed the gauge"),
    ("kink without length",
     circuit(*good()) + '[perturbation]\nkind = "kink"\namplitude = 0.005\nposition = 20.0\n',
     "perturbation.length", "a kink needs position"),
    ("kink past the end",
     circuit(*good()) + '[perturbation]\nkind = "kink"\namplitude = 0.005\nposition = 1035.0\n'
     'length = 10.0\n', "perturbation.position", "runs past the end"),
    ("position on an initial displacement",
     circuit(*good()) + '[perturbation]\nkind = "initial_displacement"\namplitude = 0.003\n'
     'position = 10.0\n', "perturbation.position", "only amplitude"),
    ("clothoid with nothing to transition",
     circuit(STRAIGHT.format(L=100.0), CLOTHOID.format(L=50.0), STRAIGHT.format(L=100.0)),
     "segments[1].type", "nothing to transition"),
]


@pytest.mark.parametrize("what, text, path, words", MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_track_refused_with_field_named(tmp_path, what, text, path, words):
    with pytest.raises(InputError) as err:
        load(tmp_path, text)
    assert err.value.path == path, str(err.value)
    assert words in err.value.message, str(err.value)
    assert str(tmp_path / "track.toml") in str(err.value)


def test_cant_rate_rule_against_speed(tmp_path):
    # 150 mm over 120 m: cant rate V*0.15/120 <= 0.070 m/s  <=>  V <= 56 m/s (default limit).
    t = load(tmp_path, circuit(*good()))
    check_speed(t, 56.0 * (1 - 1e-9))
    with pytest.raises(InputError) as err:
        check_speed(t, 57.34)
    assert err.value.path == "speed"
    msg = err.value.message
    assert "segments[1]" in msg and "71.7 mm/s" in msg and "<= 56 m/s" in msg
    assert ">= 122.9 m" in msg   # L_min = 57.34 * 0.15 / 0.070
    with pytest.raises(InputError, match="expected a running speed"):
        check_speed(t, -1.0)


def test_limits_table_sets_the_rule(tmp_path):
    t = load(tmp_path, circuit(*good()) + "[limits]\ncant_rate = 0.075\n")
    assert t.limits.cant_rate == 0.075 and t.limits.cant_gradient == pytest.approx(2.25e-3)
    check_speed(t, 57.34)      # 71.7 mm/s < 75 mm/s


def test_perturbation_parsed(tmp_path):
    t = load(tmp_path, circuit(*good()) + '[perturbation]\nkind = "kink"\namplitude = -0.004\n'
             'position = 30.0\nlength = 12.0\n')
    p = t.perturbation
    assert (p.kind, p.amplitude, p.position, p.length) == ("kink", -0.004, 30.0, 12.0)


def test_train_must_fit_on_initial_straight(tmp_path):
    t = load(tmp_path, circuit(*good()))
    check_train_fits(t, [5.0, 100.0, 199.0])
    with pytest.raises(InputError) as err:
        check_train_fits(t, [5.0, 150.0, 210.0])
    assert err.value.path == "segments[0].length" and "0 … 200 m" in err.value.message
