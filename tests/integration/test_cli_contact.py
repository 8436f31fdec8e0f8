"""CLI `raildyn contact` and `raildyn conicity` (JSON shape, files written, errors)."""

import json

import numpy as np
import pytest

from raildyn.cli import main

KEYS = {"u_m", "delta_r_m", "contact_angle_left_rad", "contact_angle_right_rad",
        "rolling_radius_left_m", "rolling_radius_right_m", "flange_contact_onset_m", "conicity"}


def test_contact_json_and_out(tmp_path, capsys):
    rc = main(["contact", "--wheel", "S1002", "--rail", "UIC60", "--gauge", "1.435",
               "--r0", "0.46", "--umax", "0.01", "--du", "1e-4", "--json",
               "--out", str(tmp_path / "out")])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == KEYS | {"two_point_contact_m"}      # the keys, one added
    assert set(out["conicity"]) == {"amplitude_m", "tan_gamma_e"}
    # two-point contact at the flange jump (|u| ≈ 6.25 mm) is reported per side
    tp = out["two_point_contact_m"]
    assert any(0.006 <= hi and lo <= 0.0065 for lo, hi in tp["left"])
    assert any(-0.0065 <= hi and lo <= -0.006 for lo, hi in tp["right"])
    u = np.array(out["u_m"])
    assert u[0] == pytest.approx(-0.01) and u.size == 201
    dr = np.array(out["delta_r_m"])
    # positive u towards the left rail: the left wheel rolls on a larger radius
    assert np.all(dr[u > 0.5e-3] > 0)
    np.testing.assert_allclose(dr, np.array(out["rolling_radius_left_m"])
                               - np.array(out["rolling_radius_right_m"]), atol=1e-15)
    onset = out["flange_contact_onset_m"]
    assert 0.006 <= onset["left"] <= 0.008 and onset["right"] == pytest.approx(-onset["left"])
    files = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"contact_table.nc", "delta_r.png", "contact_angle.png", "contact_points.png",
            "conicity.png"} <= files


def test_contact_table_text(capsys):
    assert main(["contact", "--wheel", "S1002", "--rail", "UIC60", "--gauge", "1.435",
                 "--r0", "0.46", "--umax", "0.008", "--du", "1e-4"]) == 0
    text = capsys.readouterr().out
    assert "flange contact from u =" in text and "equivalent conicity" in text
    assert "left wheel: two-point contact at u = " in text
    assert "rail inclination: 1/40 (the profile's own)" in text
    assert "requested" not in text


def test_contact_inclination_label_states_what_was_computed(capsys):
    base = ["contact", "--wheel", "S1002", "--rail", "UIC60", "--gauge", "1.435",
            "--r0", "0.46", "--umax", "0.004", "--du", "1e-4"]
    labels = {}
    for extra in ([], ["--inclination", "none"], ["--inclination", "1/40"],
                  ["--inclination", "1/20"]):
        assert main(base + extra) == 0
        line = capsys.readouterr().out.splitlines()[0]
        labels[" ".join(extra)] = line.split("rail inclination: ")[1]
    assert labels[""] == "1/40 (the profile's own)"
    assert labels["--inclination none"] == "none (requested; the profile un-canted from 1/40)"
    assert labels["--inclination 1/40"] == "1/40 (requested; the profile's own, unchanged)"
    assert labels["--inclination 1/20"] == "1/20 (requested; the profile rotated from 1/40)"


def test_contact_inclination_label_of_a_rail_file(tmp_path, capsys):
    from raildyn.contact.profiles import load_shipped_profile
    r = load_shipped_profile("UIC60")
    f = tmp_path / "rail.csv"
    np.savetxt(f, np.column_stack([r.y, r.z]) * 1e3, delimiter=",")
    base = ["contact", "--wheel", "S1002", "--rail", str(f), "--units", "mm", "--z-axis", "up",
            "--gauge", "1.435", "--r0", "0.46", "--umax", "0.004", "--du", "1e-4"]
    assert main(base) == 0
    assert "rail inclination: unknown (the profile used as drawn)" in capsys.readouterr().out
    assert main(base + ["--rail-right", "UIC60"]) == 0
    assert ("rail inclination: left unknown (the profile used as drawn), right 1/40 (the "
            "profile's own)") in capsys.readouterr().out


def test_conicity_cli_matches_library(tmp_path, capsys):
    g = 0.15
    y = np.linspace(-10, 10, 201)
    f = tmp_path / "dr.txt"
    np.savetxt(f, np.column_stack([y, 2 * g * y]))
    assert main(["conicity", "--delta-r", str(f), "--mm", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"conicity"}
    np.testing.assert_allclose(out["conicity"]["tan_gamma_e"], g, rtol=1e-4)
    assert out["conicity"]["amplitude_m"][0] == pytest.approx(1e-3)
    # with --r0/--e0 the Klingel wavelength 2π√(e0 r0/γ) is added
    assert main(["conicity", "--delta-r", str(f), "--mm", "--r0", "0.46", "--e0", "0.75",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["conicity"]["wavelength_m"],
                               2 * np.pi * np.sqrt(0.75 * 0.46 / g), rtol=1e-4)


def test_conicity_cli_errors(tmp_path, capsys):
    f = tmp_path / "dr.txt"
    y = np.linspace(-10, 10, 201)
    np.savetxt(f, np.column_stack([y, 0.3 * y]))
    assert main(["conicity", "--delta-r", str(f)]) == 2   # millimetres without --mm
    err = capsys.readouterr().err
    assert "--mm" in err and err.count("\n") == 1
    assert main(["contact", "--wheel", "S1002", "--rail", "nope.prr", "--gauge", "1.435",
                 "--r0", "0.46"]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_no_roll_option_reaches_the_en15302_setup(capsys):
    """--no-roll holds θ = 0 (EN 15302 Annex E Δr): the wheels are not rolled towards the
    flanges, so flange contact comes later than with the rigid rolling wheelset."""
    import json as _json
    from raildyn.cli import main as _main
    args = ["contact", "--wheel", "S1002", "--rail", "UIC60", "--gauge", "1.435", "--r0",
            "0.46", "--json"]
    assert _main(args) == 0
    rolled = _json.loads(capsys.readouterr().out)
    assert _main(args + ["--no-roll"]) == 0
    flat = _json.loads(capsys.readouterr().out)
    assert flat["flange_contact_onset_m"]["left"] > rolled["flange_contact_onset_m"]["left"]


def test_impossible_set_ups_are_one_line_errors_and_leave_no_folder(tmp_path, capsys):
    base = ["contact", "--wheel", "S1002", "--rail", "UIC60", "--r0", "0.46"]
    out = tmp_path / "never"
    # beyond flange climb: Δr saturates with the flange on the rail top
    assert main(base + ["--gauge", "1.435", "--umax", "0.03", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--umax" in err and "flange climb" in err
    assert not out.exists()                      # the folder is made only after success
    # flanges jammed: names the gauge and the clearance
    assert main(base + ["--gauge", "1.2"]) == 2
    err = capsys.readouterr().err
    assert "--gauge" in err and "clearance" in err and "did not converge" not in err


def test_inclination_target_and_plain_csv_units(tmp_path, capsys):
    base = ["contact", "--wheel", "S1002", "--r0", "0.46", "--gauge", "1.435", "--umax",
            "0.004", "--du", "1e-4", "--json"]
    assert main(base + ["--rail", "UIC60"]) == 0
    asis = json.loads(capsys.readouterr().out)
    # regression: --inclination 1/40 added a second 1:40 to the shipped UIC60
    assert main(base + ["--rail", "UIC60", "--inclination", "1/40"]) == 0
    same = json.loads(capsys.readouterr().out)
    assert same["delta_r_m"] == asis["delta_r_m"]
    # a plain two-column csv without a unit header needs --units / --z-axis
    from raildyn.contact.profiles import load_shipped_profile
    r = load_shipped_profile("UIC60")
    f = tmp_path / "rail.csv"
    np.savetxt(f, np.column_stack([r.y, r.z]) * 1e3, delimiter=",")
    assert main(base + ["--rail", str(f)]) == 2
    assert "units" in capsys.readouterr().err
    assert main(base + ["--rail", str(f), "--units", "mm", "--z-axis", "up"]) == 0
    plain = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(plain["delta_r_m"], asis["delta_r_m"], atol=1e-9)
