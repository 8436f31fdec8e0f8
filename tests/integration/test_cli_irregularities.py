"""CLI `raildyn irregularities` (CSV columns, JSON r.m.s. against the PSD integral, figures,
settings from a track file, errors naming the option)."""

import csv
import json
import math

import numpy as np
import pytest

from raildyn.cli import main
from raildyn.track.irregularities import read_irregularities
from raildyn.track.spectra import CHANNELS, band_variance

from ..conftest import EXAMPLES


def test_csv_json_and_figures(tmp_path, capsys):
    out_csv = tmp_path / "irr.csv"
    rc = main(["irregularities", "--spectrum", "B176-high", "--length", "5000", "--step",
               "0.25", "--seed", "1", "--csv", str(out_csv), "--band", "3:150", "--json",
               "--out", str(tmp_path / "fig")])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    with out_csv.open() as fh:
        rows = [r for r in csv.reader(fh) if not r[0].startswith("#")]
    assert rows[0] == ["distance_m", "alignment_m", "level_m", "cross_level_m", "gauge_m"]
    assert len(rows) - 1 == 20001 and float(rows[-1][0]) == 5000.0
    irr = read_irregularities(out_csv)
    for ch in CHANNELS:
        expected = math.sqrt(band_variance("B176-high", ch, (3.0, 150.0)))
        assert data["expected_rms_m"][ch] == pytest.approx(expected, rel=1e-12)
        # r.m.s. of the record equals the PSD integral (deterministic amplitudes, see
        # raildyn.track.irregularities), and the CSV holds the same record to 1e-9
        assert data["rms_m"][ch] == pytest.approx(expected, rel=1e-8)
        assert np.sqrt(np.mean(getattr(irr, ch) ** 2)) == pytest.approx(expected, rel=1e-8)
    assert data["spectrum"] == "B176-high" and data["seed"] == 1
    assert data["band_m"] == [3.0, 150.0] and data["step_m"] == 0.25
    assert {p.name for p in (tmp_path / "fig").iterdir()} == {"irregularities.png",
                                                              "irregularities_psd.png"}


def test_same_seed_same_file(tmp_path):
    for name in ("a.csv", "b.csv"):
        assert main(["irregularities", "--spectrum", "FRA-4", "--length", "600", "--seed",
                     "12", "--csv", str(tmp_path / name)]) == 0
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


def test_settings_from_a_track_file(capsys):
    rc = main(["irregularities", "--track", str(EXAMPLES / "straight_irregular_b176_high.toml"),
               "--json"])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert data["spectrum"] == "B176-high" and data["length_m"] >= 2000.0
    assert data["rms_m"]["level"] == pytest.approx(data["expected_rms_m"]["level"], rel=1e-8)


@pytest.mark.parametrize("argv, option", [
    (["--spectrum", "B176-mid", "--length", "1000", "--seed", "1"], "--spectrum"),
    (["--spectrum", "B176-high", "--length", "1000", "--seed", "1", "--band", "150:3"],
     "--band"),
    (["--spectrum", "B176-high", "--length", "1000", "--seed", "1", "--band", "3-150"],
     "--band"),
    (["--spectrum", "B176-high", "--length", "1000", "--seed", "1", "--step", "2"], "--step"),
    (["--spectrum", "B176-high", "--length", "100", "--seed", "1"], "--length"),
    (["--spectrum", "B176-high", "--length", "1000"], "--seed"),
    (["--track", str(EXAMPLES / "curve_R1500.toml")], "--track"),
    (["--track", str(EXAMPLES / "straight_irregular_b176_high.toml"), "--seed", "2"],
     "--seed"),
])
def test_errors_name_the_option(argv, option, capsys):
    assert main(["irregularities"] + argv) == 2
    err = capsys.readouterr().err
    assert f"error: {option}:" in err and "Traceback" not in err


def test_text_table_heads_the_expected_rms_as_such(capsys):
    """The second column is the square root of the PSD's band integral: an r.m.s. [mm], headed
    so (it was headed 'PSD integral [mm]'), equal to the JSON's expected_rms_m."""
    argv = ["irregularities", "--track", str(EXAMPLES / "straight_irregular_b176_high.toml")]
    assert main(argv) == 0
    text = capsys.readouterr().out
    head = next(line for line in text.splitlines() if line.startswith("channel"))
    assert "expected r.m.s. [mm]" in head and "PSD integral" not in head
    assert main(argv + ["--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    row = next(line for line in text.splitlines() if line.startswith("level"))
    assert float(row.split()[2]) == pytest.approx(data["expected_rms_m"]["level"] * 1e3,
                                                  abs=1e-4)
