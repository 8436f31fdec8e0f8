"""Profile readers per format, conventions and malformed files (raildyn.contact.profiles)."""

import numpy as np
import pytest

from raildyn.contact.profiles import (Profile, flange_height, incline_rail, load_shipped_profile,
                                      rail_head_width, read_profile)
from raildyn.errors import InputError


@pytest.fixture(scope="module")
def mbench(shared_data):
    return shared_data / "profiles" / "contact_mbench"


def test_shipped_s1002_flange_height():
    # S1002 nominal flange height 28 mm (EN 13715); the MBench file gives 27.9995 mm
    w = load_shipped_profile("S1002")
    assert flange_height(w) == pytest.approx(0.028, abs=5e-6)
    # convention: flange (lowest point, z up) at negative y, taping line z(0) = 0
    assert w.y[np.argmin(w.z)] < -0.05
    assert w.mirrored is False  # mirror.y = 1 of the SIMPACK header already put it at -y
    assert np.interp(0.0, w.y, w.z) == pytest.approx(0.0, abs=1e-12)


def test_shipped_uic60_head_width():
    # UIC60 (60E1) head width 72 mm; MBench file un-inclined: 71.99 mm at 14 mm below top
    r = load_shipped_profile("UIC60")
    assert r.inclination == pytest.approx(1 / 40)
    assert rail_head_width(r, 0.014) == pytest.approx(0.072, abs=0.1e-3)
    assert rail_head_width(r, 0.016) == pytest.approx(0.07217, abs=0.05e-3)


def test_simpack_mirror_and_inversion_match_coarse_file(mbench):
    # v3 is stored flange at +y with mirror.y = 1; the coarse file is stored flange at -y.
    fine = read_profile(mbench / "MBench_S1002_v3.prw")
    coarse = read_profile(mbench / "MBench_S1002_coars.prw")
    y = np.linspace(-0.05, 0.035, 50)
    assert np.max(np.abs(np.interp(y, fine.y, fine.z) - np.interp(y, coarse.y, coarse.z))) < 5e-5


def test_miniprof_ban_equals_simpack_rail(mbench):
    prr = read_profile(mbench / "MBench_UIC60_v3.prr")
    ban = read_profile(mbench / "MBench_UIC60_v3.ban", "rail")
    np.testing.assert_allclose(ban.y, prr.y, atol=2e-8)
    np.testing.assert_allclose(ban.z, prr.z, atol=2e-7)
    # gauge side at -y: the top of the 1:40 rail is at the field side of the head centre
    assert prr.y[np.argmax(prr.z)] > prr.y[0] + 0.036


def test_csv_with_unit_header_and_z_down(shared_data, mbench):
    csv = read_profile(shared_data / "profiles" / "csv" / "S1002_MBench_v3.csv", "wheel",
                       z_axis="down")
    prw = read_profile(mbench / "MBench_S1002_v3.prw")
    assert csv.mirrored  # stored flange at +y: mirrored to the convention
    np.testing.assert_allclose(csv.y, prw.y, atol=1e-8)
    np.testing.assert_allclose(csv.z, prw.z, atol=1e-8)


def test_en15302_dat(shared_data):
    d = shared_data / "profiles" / "en15302_reference"
    w = read_profile(d / "RUIC519A.dat")
    assert w.kind == "wheel"
    assert flange_height(w) == pytest.approx(0.028, abs=1e-6)
    r = read_profile(d / "SUIC519A.dat")
    assert r.kind == "rail" and r.z.max() == pytest.approx(0.4918e-3, abs=1e-7)


def test_inclination_rotates_top_to_field_side():
    r = load_shipped_profile("UIC60")
    flat = incline_rail(r, "none")          # target: un-cant the 1:40 of the shipped file
    steeper = incline_rail(r, "1/20")
    top = lambda p: p.y[np.argmax(p.z)]
    # crown radius 300 mm: each 1:40 moves the top point ~7.5 mm to the field side
    assert top(r) - top(flat) == pytest.approx(7.5e-3, abs=1.0e-3)
    # beyond 1:40 the top enters the R80 zone of the crown: shift between 80/40 and 300/40 mm
    assert 2.0e-3 < top(steeper) - top(r) < 7.5e-3
    assert flat.inclination == 0.0 and steeper.inclination == pytest.approx(1 / 20)
    with pytest.raises(InputError, match="inclination"):
        incline_rail(r, "1/30")


def test_inclination_is_a_target_not_applied_twice():
    # regression: incline_rail(UIC60, "1/40") used to add a second 1:40 to the shipped rail,
    # already canted 1:40 (top moved ~4 mm further to the field side)
    r = load_shipped_profile("UIC60")
    assert incline_rail(r, "1/40") is r
    np.testing.assert_array_equal(incline_rail(r, 1 / 40).z, r.z)
    # the old additive behaviour on request
    double = incline_rail(r, "1/40", relative=True)
    assert double.inclination == pytest.approx(1 / 20)
    np.testing.assert_allclose(double.z, incline_rail(r, "1/20").z, atol=1e-15)
    # upright -> 1:40 -> back to upright returns the points (rotation by the differences)
    flat = incline_rail(r, "none")
    again = incline_rail(incline_rail(flat, "1/40"), "none")
    np.testing.assert_allclose(np.interp(flat.y, again.y, again.z), flat.z, atol=1e-9)
    # a rail read from a file has an unknown inclination: the requested one is applied fully
    yr = np.linspace(-0.035, 0.035, 141)
    plain = Profile(yr, -yr ** 2 / 0.6, "rail", name="crown R300")
    assert plain.inclination is None
    canted = incline_rail(plain, "1/40")
    assert canted.inclination == pytest.approx(1 / 40)
    # the top of an R300 crown moves by R·tan(angle) = 7.5 mm towards the field side
    assert canted.y[np.argmax(canted.z)] == pytest.approx(7.5e-3, abs=0.5e-3)


def test_curvature_of_exact_circles():
    # closed form: a circle of radius R has κ = ±1/R everywhere (sign: z'' > 0 positive);
    # the Akima second derivative on these points ranged over -0.6 ... 7.8 1/m for R = 0.3 m
    for R, lo, hi in ((0.3, -0.03, 0.03), (0.013, -0.0115, 0.0115)):
        y = np.linspace(lo, hi, int(round((hi - lo) / 2e-4)) + 1)
        crown = Profile(y, np.sqrt(R ** 2 - y ** 2) - R, "rail")           # convex rail: κ < 0
        inner = (y > lo + 2e-3) & (y < hi - 2e-3)
        # window bias O((window/R)²/10): 0.13 % for R13 with the 1.5 mm window
        np.testing.assert_allclose(crown.curvature(y[inner]), -1.0 / R, rtol=3e-3)
    # curvature is a property of the shape: the same in a canted frame
    yr = np.linspace(-0.035, 0.035, 351)
    crown = Profile(yr, np.sqrt(0.3 ** 2 - yr ** 2) - 0.3, "rail")
    canted = incline_rail(crown, "1/20")
    yc = np.linspace(-0.02, 0.02, 9)
    np.testing.assert_allclose(canted.curvature(yc), -1 / 0.3, rtol=2e-3)
    with pytest.raises(InputError, match="curvature_window"):
        crown.curvature(0.0, window=0.1)


def test_uic60_crown_curvature():
    # UIC60 (60E1) head: R300 crown, R80 beside it (EN 13674-1); the shipped MBench file is
    # canted 1:40 and its top point lies at y = -0.2 mm
    r = load_shipped_profile("UIC60")
    y_top = r.y[np.argmax(r.z)]
    near = y_top + np.linspace(-2e-3, 2e-3, 9)
    np.testing.assert_allclose(-r.curvature(near), 1 / 0.3, rtol=0.10)
    assert -r.curvature(y_top + 10e-3) == pytest.approx(1 / 0.08, rel=0.10)


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def _s1002_lines(mbench, n=None):
    w = read_profile(mbench / "MBench_S1002_v3.prw")
    pts = np.column_stack([w.y, w.z]) * 1000
    return pts if n is None else pts[:n]


def test_malformed_too_few_points(tmp_path):
    p = _write(tmp_path, "few.csv", "y_mm,z_mm\n0,0\n1,0.1\n2,0.2\n")
    with pytest.raises(InputError, match="at least"):
        read_profile(p, "wheel", z_axis="up")


def test_malformed_nan(tmp_path, mbench):
    pts = _s1002_lines(mbench)
    pts[10, 1] = np.nan
    p = _write(tmp_path, "nan.csv", "y_mm,z_mm\n" + "\n".join(f"{a},{b}" for a, b in pts))
    with pytest.raises(InputError, match="not finite"):
        read_profile(p, "wheel", z_axis="up")


def test_malformed_non_monotonic(tmp_path, mbench):
    pts = _s1002_lines(mbench)
    rng = np.random.default_rng(0)
    pts = pts[rng.permutation(len(pts))]
    p = _write(tmp_path, "shuffled.csv", "y_mm,z_mm\n" + "\n".join(f"{a},{b}" for a, b in pts))
    with pytest.raises(InputError, match="not a graph"):
        read_profile(p, "wheel", z_axis="up")


def test_malformed_units_off(tmp_path, mbench):
    pts = _s1002_lines(mbench)
    p = _write(tmp_path, "mm_as_m.csv", "y_m,z_m\n" + "\n".join(f"{a},{b}" for a, b in pts))
    with pytest.raises(InputError, match="unit"):
        read_profile(p, "wheel", z_axis="up")
    q = _write(tmp_path, "nounit.txt", "\n".join(f"{a} {b}" for a, b in pts))
    with pytest.raises(InputError, match="units"):
        read_profile(q, "wheel", z_axis="up")
    with pytest.raises(InputError, match="z_axis"):
        read_profile(q, "wheel", units="mm")


def test_malformed_simpack_and_ban(tmp_path):
    p = _write(tmp_path, "empty.prw", "header.begin\n type = 1\nheader.end\n")
    with pytest.raises(InputError, match="point.begin"):
        read_profile(p)
    q = _write(tmp_path, "bad.ban", "Filename=x\n1.0\t2.0\n")
    with pytest.raises(InputError, match="ColumnDef"):
        read_profile(q, "rail")
    r = _write(tmp_path, "bad.prr", "spline.begin\n mirror.y = 2\n point.begin\n"
               + "\n".join(f"{i} 0" for i in range(20)) + "\n point.end\nspline.end\n")
    with pytest.raises(InputError, match="mirror.y"):
        read_profile(r)
    with pytest.raises(InputError, match="does not exist"):
        read_profile(tmp_path / "missing.prw")
    with pytest.raises(InputError, match="shipped"):
        load_shipped_profile("S1003")


def test_inclination_as_text_or_number():
    """The command line gives the inclination as text: a tangent written as a number is
    accepted as the message says; out of range and unknown words are refused with the range."""
    from raildyn.contact.profiles import parse_inclination
    assert parse_inclination("0.03") == 0.03 and parse_inclination(" -0.05 ") == -0.05
    assert parse_inclination("1/40") == 1 / 40 and parse_inclination(None) == 0.0
    for bad in ("steep", "0.2", 0.2, "nan"):
        with pytest.raises(InputError, match="inclination.*between -0.1 and 0.1"):
            parse_inclination(bad)
