"""Property-based fuzzing of every description (issue "hardening"): train, track, profile and
study inputs derived from the examples and the schema, with out-of-range, wrong-type and
non-finite values, end in a clear error (:class:`raildyn.errors.RaildynError`) or a valid
result — never another exception; on the command line, exit status 0 or one error line. Each
valid train is also assembled (and its modes computed:
the models are small), each valid track built into its alignment.

1700 generated inputs per run (250 per description test, 100 per command-line test;
derandomised: the same inputs on every run), well under a minute.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from raildyn.errors import RaildynError  # noqa: E402
from raildyn.spec.schema import read_toml  # noqa: E402

from ..conftest import EXAMPLES  # noqa: E402

FUZZ = settings(max_examples=250, derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

_DELETE = object()

SPECIAL = [0.0, -0.0, -1.0, 1.0, 1e300, -1e300, 1e-300, 5e-324, 1e13, 1e-13, 2.0 ** 63,
           math.nan, math.inf, -math.inf]

# A hostile value: any float (NaN, ±inf included), a huge integer, a wrong type, a nested list.
HOSTILE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(SPECIAL), st.sampled_from(SPECIAL), st.sampled_from(SPECIAL),
    st.integers(min_value=-2 ** 70, max_value=2 ** 70),
    st.booleans(),
    st.text(max_size=8),
    st.lists(st.one_of(st.floats(), st.integers(), st.text(max_size=3)), max_size=4),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
    st.recursive(st.integers(), lambda c: st.lists(c, max_size=2), max_leaves=6),
    st.just(_DELETE),
)
# A plausible number scaled far out: passes the type check and stresses the ranges.
SCALE = st.sampled_from([0.0, -1.0, 1e-12, 1e-6, 1e-3, 0.5, 2.0, 1e3, 1e6, 1e9, 1e12])


def _leaves(node, path=()):
    """Paths of every value of a raw TOML tree (tables and list items included)."""
    out = [path] if path else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _leaves(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _leaves(v, path + (i,))
    return out


def _schema_paths(raw, schema):
    """Every field path of ``schema`` (``<name>`` entries resolved to the names in ``raw``),
    including optional tables and fields the file leaves out."""
    from raildyn.spec.schema import field_reference
    out = []
    for dotted, *_ in field_reference(schema):
        if "[i]" in dotted:
            continue
        paths = [()]
        for key in dotted.split("."):
            nxt = []
            for p in paths:
                if key == "<name>":
                    node = _get(raw, p) if _has(raw, p) else {}
                    nxt += [p + (k,) for k in (node if isinstance(node, dict) else {})]
                else:
                    nxt.append(p + (key,))
            paths = nxt
        out += paths
    return out


def _has(raw, path):
    try:
        _get(raw, path)
        return True
    except (KeyError, IndexError, TypeError):
        return False


def _set(raw, path, value):
    node = raw
    for k in path[:-1]:
        if isinstance(node, dict) and k not in node:
            node[k] = {}                # an optional table the file leaves out
        node = node[k]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


def _get(raw, path):
    for k in path:
        raw = raw[k]
    return raw


def _mutations(raw, schema=None):
    """1-3 (path, value) changes of ``raw``: hostile values or numbers scaled out of range, at
    the file's values and (with ``schema``) at every field of the schema."""
    paths = _leaves(raw)
    if schema is not None:
        paths += [p for p in _schema_paths(raw, schema) if p not in paths]
    numeric = [p for p in paths if _has(raw, p) and isinstance(_get(raw, p), (int, float))
               and not isinstance(_get(raw, p), bool)]
    # numbers twice as often: they carry the physics
    one = st.tuples(st.one_of(st.sampled_from(paths), st.sampled_from(numeric)),
                    st.one_of(HOSTILE, SCALE.map(lambda f: ("scale", f))))
    return st.lists(one, min_size=1, max_size=3)


def _apply(raw, changes):
    out = copy.deepcopy(raw)
    for path, value in changes:
        try:
            old = _get(out, path)
        except (KeyError, IndexError, TypeError):
            old = None                            # a field the file leaves out
        if isinstance(value, tuple) and value and value[0] == "scale":
            if isinstance(old, bool) or not isinstance(old, (int, float)):
                continue
            value = type(old)(old * value[1]) if isinstance(old, float) else int(old * value[1])
        if value is _DELETE and old is None:
            continue
        try:
            _set(out, path, value)
        except (KeyError, IndexError, TypeError):
            continue                              # an earlier change replaced a parent
    return out


TRAIN_RAW = read_toml(EXAMPLES / "talgo_like_5.toml")
RIG_RAW = read_toml(EXAMPLES / "wheelset_rig.toml")
TRACK_RAW = read_toml(EXAMPLES / "curve_R1500.toml")
STUDY_RAW = read_toml(EXAMPLES / "study_intercar_yaw.toml")


def _check_train(raw):
    from raildyn.linear.modal import modes
    from raildyn.model.assembly import assemble
    from raildyn.spec.train import parse
    try:
        desc = parse(raw)
        model = assemble(desc)
        assert all(np.isfinite(getattr(model, k)).all() for k in ("M", "K", "D0", "D1", "G"))
        if model.n_states <= 80:
            res = modes(model, 30.0)
            assert np.isfinite(res.eigenvalues).all()
    except RaildynError:
        pass


@FUZZ
@given(st.data())
def test_train_descriptions(data):
    from raildyn.spec.train import TRAIN_SCHEMA
    _check_train(_apply(TRAIN_RAW, data.draw(_mutations(TRAIN_RAW, TRAIN_SCHEMA))))


@FUZZ
@given(st.data())
def test_rig_descriptions(data):
    from raildyn.spec.train import RIG_SCHEMA
    _check_train(_apply(RIG_RAW, data.draw(_mutations(RIG_RAW, RIG_SCHEMA))))


@FUZZ
@given(st.data())
def test_track_descriptions(data):
    from raildyn.track.alignment import build_alignment
    from raildyn.track.spec import TRACK_SCHEMA, parse_track
    raw = _apply(TRACK_RAW, data.draw(_mutations(TRACK_RAW, TRACK_SCHEMA)))
    try:
        build_alignment(parse_track(raw))
    except RaildynError:
        pass


@FUZZ
@given(st.data())
def test_study_descriptions(data):
    from raildyn.studies.spec import parse_study
    raw = _apply(STUDY_RAW, data.draw(_mutations(STUDY_RAW)))
    try:
        s = parse_study(raw, base_dir=EXAMPLES)
        for _ in zip(range(3), s.cases()):
            pass
        from raildyn.studies import get_analysis
        get_analysis(s.analysis).prepare_options(s.options) if hasattr(
            get_analysis(s.analysis), "prepare_options") else None
    except RaildynError:
        pass


_S1002 = None


def _wheel_points():
    global _S1002
    if _S1002 is None:
        from raildyn.contact.profiles import load_shipped_profile
        w = load_shipped_profile("S1002")
        _S1002 = (np.asarray(w.y) * 1e3, np.asarray(w.z) * 1e3)
    return _S1002


@FUZZ
@given(kind=st.sampled_from(["wheel", "rail", "bogie"]),
       op=st.sampled_from(["none", "reverse", "mirror", "flip_z", "scale", "duplicate", "nan",
                           "truncate", "shuffle", "noise"]),
       factor=st.sampled_from([1e-3, 1.0, 1e3, -1.0]),
       index=st.integers(min_value=0, max_value=398),
       units=st.sampled_from(["mm", "m", None, "inch"]),
       z_axis=st.sampled_from(["up", "down", None]))
def test_profile_files(tmp_path_factory, kind, op, factor, index, units, z_axis):
    from raildyn.contact.profiles import read_profile
    y, z = (a.copy() for a in _wheel_points())
    if op == "reverse":
        y, z = y[::-1], z[::-1]
    elif op == "mirror":
        y = -y
    elif op == "flip_z":
        z = -z
    elif op == "scale":
        y, z = y * factor, z * factor
    elif op == "duplicate":
        y, z = np.insert(y, index, y[index]), np.insert(z, index, z[index])
    elif op == "nan":
        z[index] = np.nan
    elif op == "truncate":
        y, z = y[: index % 20], z[: index % 20]
    elif op == "shuffle":
        perm = np.random.default_rng(index).permutation(y.size)
        y, z = y[perm], z[perm]
    elif op == "noise":
        z = z + np.random.default_rng(index).normal(0.0, 5.0, z.size)
    path = tmp_path_factory.mktemp("p") / "profile.csv"
    path.write_text("y,z\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(y, z)))
    try:
        p = read_profile(path, kind, units=units, z_axis=z_axis)
    except RaildynError:
        return
    assert p.kind == kind and np.all(np.diff(p.y) > 0)
    # the points are an S1002 wheel (in mm, z up) merely reordered: never a valid rail
    assert not (kind == "rail" and op in ("none", "reverse") and units == "mm"
                and z_axis == "up"), "a wheel profile was accepted as a rail"


@FUZZ
@given(st.tuples(st.one_of(st.floats(), st.sampled_from(SPECIAL), st.text(max_size=4)),
                 st.one_of(st.floats(), st.sampled_from(SPECIAL)),
                 st.one_of(st.floats(), st.sampled_from(SPECIAL + [1e-9, 0.1]))),
       st.sampled_from([":", ":", "::", ",", ""]))
def test_speed_range_strings(parts, sep):
    from raildyn.linear.stability import parse_speed_range
    text = sep.join(str(p) for p in parts)
    try:
        v = parse_speed_range(text)
        assert v.size <= 5000 and np.isfinite(v).all()
    except RaildynError:
        pass


NUMBER_TEXT = st.one_of(st.floats().map(repr), st.sampled_from(SPECIAL).map(repr),
                        st.integers(-10 ** 30, 10 ** 30).map(str),
                        st.sampled_from(["", "x", "1e", "--", "1,5", "0x10", "[1]", "nan",
                                         "-inf", "1e309"]))


def _cli(argv, capsys):
    """Run the CLI in-process: a result (exit 0) or one error line (exit 1 or 2); argparse's
    own usage errors (SystemExit 2) count as clear errors."""
    from raildyn.cli import main
    try:
        code = main(argv)
    except SystemExit as exc:
        assert exc.code == 2
        capsys.readouterr()
        return
    err = capsys.readouterr().err.strip()
    assert code in (0, 1, 2)
    if code:
        assert len(err.splitlines()) == 1 and "Traceback" not in err, err


@settings(max_examples=100, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(law=st.sampled_from(["kalker-linear", "fastsim", "polach", "shen-hedrick-elkins",
                            "johnson-vermeulen", "none"]),
       values=st.lists(NUMBER_TEXT, min_size=6, max_size=6))
def test_creep_command_line(capsys, law, values):
    opts = ["--normal-force", "--a", "--b", "--xi", "--eta", "--spin"]
    _cli(["creep", "--law", law] + [f"{o}={v}" for o, v in zip(opts, values)], capsys)


@settings(max_examples=100, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(path=st.sampled_from(["cars.end.mass", "contact.f22", "suspensions.air.height",
                             "intercar_types.standard.yaw_damping", "composition",
                             "model.gravity", "name", "cars"]),
       value=NUMBER_TEXT, speed=NUMBER_TEXT)
def test_modes_command_line(capsys, path, value, speed):
    _cli(["modes", str(EXAMPLES / "talgo_like_5.toml"), f"--speed={speed}", "--set",
          f"{path}={value}"], capsys)


def _train_with_nonlinear(tmp_path, name, text):
    path = tmp_path / f"{name}.toml"
    path.write_text((EXAMPLES / "talgo_like_5.toml").read_text() + "\n[nonlinear]\n" + text)
    return str(path)


def test_simulate_names_the_file_field_or_the_option(tmp_path, capsys):
    from raildyn.cli import main
    track = str(EXAMPLES / "curve_R1500.toml")
    cases = [
        ([_train_with_nonlinear(tmp_path, "law", 'creep_law = "magic"\n')],
         "nonlinear.creep_law: got 'magic'"),
        ([str(EXAMPLES / "talgo_like_5.toml"), "--creep-law", "magic"],
         "--creep-law: unknown creep law 'magic'"),
        ([_train_with_nonlinear(tmp_path, "wheel", 'wheel_profile = "nosuchprofile.prw"\n')],
         "nonlinear.wheel_profile: got 'nosuchprofile.prw': not a shipped profile name "
         "(S1002, UIC60)"),
    ]
    for argv, words in cases:
        code = main(["simulate", argv[0], "--track", track, "--speed", "30", "--t-end", "0.5",
                     "--quiet"] + argv[1:])
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1 and words in err, err
    bad_track = tmp_path / "track.toml"
    bad_track.write_text(open(track).read().replace('profile = "UIC60"', 'profile = "UIC99"'))
    code = main(["simulate", str(EXAMPLES / "talgo_like_5.toml"), "--track", str(bad_track),
                 "--speed", "30", "--t-end", "0.5", "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "rails.profile: got 'UIC99'" in err and str(bad_track) in err, err
