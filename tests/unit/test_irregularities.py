"""Synthesised and measured track irregularities (raildyn.track.irregularities).

Checks of issue "excitation-comfort": the Welch PSD of a long synthetic track equals the target
PSD within ±10 % over the band; the mean square equals the band integral of the PSD; same
seed → same track; bad measured files and bad arguments are refused naming the line / field.
"""

import numpy as np
import pytest

from raildyn.errors import InputError
from raildyn.track.irregularities import (CSV_COLUMNS, Irregularities, read_irregularities,
                                          synthesise, welch_psd, write_irregularities_csv)
from raildyn.track.spectra import CHANNELS, TrackSpectrum, band_variance, track_psd

BAND = (3.0, 150.0)


@pytest.fixture(scope="module")
def long_track():
    # 400 km at 1 m: 400 000 points (a smooth FFT size); Welch with 2.4 km Hann segments and
    # 50 % overlap averages ~330 segments. Measured spread of the ratio estimate/target over
    # the band: within ±7 % for several seeds (with deterministic harmonic amplitudes the
    # estimate varies less than the chi-square law of a Gaussian record would give).
    return synthesise("B176-high", 399_999.0, 1.0, seed=2, wavelength_band=BAND)


def test_welch_psd_matches_target_within_10_percent_over_the_band(long_track):
    w, psd = welch_psd(long_track, segment_length=2400.0)
    dw = w[1] - w[0]
    lo, hi = 2 * np.pi / BAND[1], 2 * np.pi / BAND[0]
    # Leave out the two Welch bins next to each band edge: the Hann main lobe (±2 bins) sees
    # the step of the band-limited PSD there (the estimate falls to ~50 % at the edge).
    inside = (w >= lo + 2 * dw) & (w <= hi - 2 * dw)
    assert inside.sum() > 750
    for ch in CHANNELS:
        ratio = psd[ch][inside] / track_psd("B176-high", ch, w[inside])
        assert np.all(np.abs(ratio - 1.0) < 0.10), (ch, ratio.min(), ratio.max())
        # and (beyond the window's leakage) no power outside the band: < 0.1 % of the total
        far = (w > 0) & ((w < lo - 3 * dw) | (w > hi + 3 * dw))
        assert psd[ch][far].sum() * dw < 1e-3 * long_track.rms()[ch] ** 2


@pytest.mark.parametrize("name", ["B176-low", "B176-high", "FRA-1", "FRA-6"])
def test_mean_square_equals_band_integral(name):
    # The harmonics are orthogonal over the record (one period), so the mean square equals
    # sum P_k = integral of S over the band up to the quadrature error of both sides (the band
    # integral by scipy quad to 1e-10, the harmonic powers by Gauss-Legendre): tolerance 1e-8.
    irr = synthesise(name, 2000.0, 0.25, seed=5)
    rms = irr.rms()
    for ch in CHANNELS:
        assert rms[ch] ** 2 == pytest.approx(band_variance(name, ch, BAND), rel=1e-8)
        assert abs(np.mean(getattr(irr, ch))) < 1e-12


def test_grid_and_band_of_a_short_record():
    irr = synthesise("FRA-5", 1000.1, 0.3, seed=0, wavelength_band=(2.0, 40.0))
    assert irr.step == pytest.approx(0.3)
    assert irr.distance[0] == 0.0 and irr.distance[-1] >= 1000.1
    assert irr.distance.size == int(np.ceil(1000.1 / 0.3)) + 1
    w, psd = welch_psd(irr, segment_length=200.0)
    # a 100 m wavelength is outside the 2-40 m band: nothing there
    i = np.argmin(np.abs(w - 2 * np.pi / 100.0))
    assert psd["level"][i] < 1e-3 * track_psd("FRA-5", "level", w[i])


def test_same_seed_same_track_different_seed_different_track():
    a = synthesise("B176-high", 1500.0, 0.25, seed=1)
    b = synthesise("B176-high", 1500.0, 0.25, seed=1)
    c = synthesise("B176-high", 1500.0, 0.25, seed=2)
    for ch in CHANNELS:
        np.testing.assert_array_equal(getattr(a, ch), getattr(b, ch))
        assert not np.allclose(getattr(a, ch), getattr(c, ch))
    # the four channels are independent draws: level and alignment are not proportional
    corr = np.corrcoef(a.level, a.alignment)[0, 1]
    assert abs(corr) < 0.3


def test_custom_spectrum_object_is_accepted():
    white = TrackSpectrum("flat", lambda ch, w: np.full(np.shape(w), 1e-8), "test")
    irr = synthesise(white, 600.0, 0.5, seed=3, wavelength_band=(5.0, 100.0))
    expected = 1e-8 * (2 * np.pi / 5.0 - 2 * np.pi / 100.0)
    assert irr.rms()["gauge"] ** 2 == pytest.approx(expected, rel=1e-10)


def test_rails_and_scale():
    irr = synthesise("B176-low", 300.0, 0.5, seed=4)
    r = irr.rails()
    np.testing.assert_allclose(r["y_left"] - r["y_right"], irr.gauge, atol=1e-15)
    np.testing.assert_allclose(0.5 * (r["z_left"] + r["z_right"]), irr.level, atol=1e-15)
    half = irr.scaled(0.5)
    np.testing.assert_allclose(half.cross_level, 0.5 * irr.cross_level)
    ds = irr.to_dataset()
    assert ds["level"].attrs["units"] == "m" and ds["distance"].size == irr.distance.size


@pytest.mark.parametrize("kwargs, field", [
    (dict(length=-1.0), "length"),
    (dict(length=100.0), "length"),                 # shorter than lambda_max = 150 m
    (dict(step=0.0), "step"),
    (dict(step=2.0), "step"),                       # > lambda_min / 2 = 1.5 m
    (dict(seed=-3), "seed"),
    (dict(seed=1.5), "seed"),
    (dict(wavelength_band=(150.0, 3.0)), "wavelength_band"),
    (dict(wavelength_band=(25.0, 25.0)), "wavelength_band"),
    (dict(spectrum="B176-mid"), "spectrum"),
    (dict(length=1e7, step=0.25), "length"),        # memory limit
])
def test_bad_synthesis_arguments(kwargs, field):
    args = dict(spectrum="B176-high", length=1000.0, step=0.25, seed=1)
    args.update(kwargs)
    with pytest.raises(InputError) as e:
        synthesise(**args)
    assert e.value.path == field
    if kwargs.get("length") == 1e7:
        assert "MiB" in e.value.message


def test_csv_round_trip(tmp_path):
    irr = synthesise("B176-high", 400.0, 0.25, seed=9)
    p = write_irregularities_csv(irr, tmp_path / "irr.csv")
    head = p.read_text().splitlines()
    assert head[0].startswith("#") and head[1] == ",".join(CSV_COLUMNS)
    back = read_irregularities(p)
    np.testing.assert_allclose(back.distance, irr.distance, atol=1e-9)
    for ch in CHANNELS:
        # 10 significant digits in the file
        np.testing.assert_allclose(getattr(back, ch), getattr(irr, ch), rtol=1e-9,
                                   atol=1e-18)


def test_csv_column_order_is_free(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("gauge_m,distance_m,level_m,alignment_m,cross_level_m\n"
                 "0.001,10.0,0.002,0.003,0.004\n0.0,10.5,0.0,0.0,0.0\n0.0,11.0,0.0,0.0,0.0\n")
    irr = read_irregularities(p)
    assert (irr.gauge[0], irr.level[0], irr.alignment[0], irr.cross_level[0]) == (
        0.001, 0.002, 0.003, 0.004)
    assert irr.distance[0] == 10.0 and irr.step == 0.5


def _csv(tmp_path, text):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    return p


HEADER = "distance_m,alignment_m,level_m,cross_level_m,gauge_m\n"


@pytest.mark.parametrize("text, path, words", [
    (HEADER + "0,0,0,0,0\n1,0,0,0,0\n0.5,0,0,0,0\n", "line 4, column distance_m",
     "does not increase"),
    (HEADER + "0,0,0,0,0\n1,0,0,0,0\n1,0,0,0,0\n", "line 4, column distance_m",
     "does not increase"),
    (HEADER + "0,0,0,0,0\n1,0,nan,0,0\n2,0,0,0,0\n", "line 3, column level_m", "finite"),
    (HEADER + "0,0,0,0,0\n1,0,0,,0\n", "line 3, column cross_level_m", "finite"),
    (HEADER + "0,0,0,0,0\n1,0,0,abc,0\n", "line 3, column cross_level_m", "abc"),
    ("distance_m,alignment_m,vertical_m,cross_level_m,gauge_m\n0,0,0,0,0\n1,0,0,0,0\n",
     "line 1", "vertical_m"),
    ("distance_m,alignment_m,level_m,cross_level_m\n0,0,0,0\n1,0,0,0\n", "line 1",
     "missing column(s) gauge_m"),
    ("# measured 2024\n" + HEADER + "0,0,0,0,0\n0.25,0,0,0,0\n0.5,0,0,0\n", "line 5",
     "fields"),
    (HEADER + "0,0,0,0,0\n0.25,0,0,0,0\n0.5,0,0,0,0\n0.8,0,0,0,0\n1.0,0,0,0,0\n",
     "line 5, column distance_m", "non-uniform"),
    (HEADER + "0,0,0,0,0\n", "", "at least 2"),
    ("", "", "empty"),
])
def test_bad_measured_files_name_the_line(tmp_path, text, path, words):
    with pytest.raises(InputError) as e:
        read_irregularities(_csv(tmp_path, text))
    assert e.value.path == path
    assert words in e.value.message
    assert e.value.source is not None


def test_missing_sample_is_named_at_the_gap(tmp_path):
    # a 0.25 m grid without the sample at 2.5 m: 2.25 m on line 12, 2.75 m on line 13; the
    # samples before the gap are on the grid and must not be named
    s = [v for v in np.arange(21) * 0.25 if v != 2.5]
    text = "# measured\n" + HEADER + "".join(f"{v:g},0,0,0,0\n" for v in s)
    with pytest.raises(InputError) as e:
        read_irregularities(_csv(tmp_path, text))
    assert e.value.path == "line 13, column distance_m"
    assert "2.75 m follows 2.25 m (line 12)" in e.value.message
    assert "step of 0.5 m" in e.value.message and "step is 0.25 m" in e.value.message


def test_drifting_grid_is_named_by_its_deviation(tmp_path):
    # every step within 0.1 % of the median, but the grid drifts off the uniform one
    ds = 0.25 * (1 + 0.0009 * np.where(np.arange(40) < 20, 1.0, -1.0))
    s = np.concatenate([[0.0], np.cumsum(ds)])
    text = HEADER + "".join(f"{v:.9f},0,0,0,0\n" for v in s)
    with pytest.raises(InputError) as e:
        read_irregularities(_csv(tmp_path, text))
    assert "off the uniform grid" in e.value.message


def test_rounded_distances_are_accepted_and_snapped(tmp_path):
    # distances printed to 0.1 mm with a 1/3 m step: within the 0.1 % tolerance
    s = np.round(np.arange(7) / 3.0, 4)
    lines = [HEADER] + [f"{v},0,0,0,0\n" for v in s]
    irr = read_irregularities(_csv(tmp_path, "".join(lines)))
    np.testing.assert_allclose(np.diff(irr.distance), 2.0 / 6.0, rtol=1e-12)


def test_missing_file():
    with pytest.raises(InputError) as e:
        read_irregularities("/nonexistent/irr.csv")
    assert "not found" in e.value.message


def test_irregularities_refuses_inconsistent_arrays():
    s = np.arange(5.0)
    with pytest.raises(InputError):
        Irregularities(s, np.zeros(4), np.zeros(5), np.zeros(5), np.zeros(5))
    with pytest.raises(InputError):
        Irregularities(s[::-1], *(np.zeros(5),) * 4)
