"""Track irregularities along the distance: the data every consumer reads, and how to make it.

An :class:`Irregularities` holds the four channels of :data:`raildyn.track.spectra.CHANNELS`
(alignment, level, cross level, gauge; conventions and units in :mod:`raildyn.track.spectra`
and ``docs/nomenclature.md``) sampled on a uniform grid of the distance s along the track
centre line [m]. Synthesis from a standard spectrum (:func:`synthesise`) and reading of
measured files (:func:`read_irregularities`) produce one; the nonlinear runs and the plots read
it.

Synthesis method (:func:`synthesise`)
-------------------------------------
Spectral representation by a sum of harmonics with deterministic amplitudes and independent
uniform random phases (Shinozuka & Jan, *J. Sound Vib.* 25 (1972); Shinozuka & Deodatis,
*Appl. Mech. Rev.* 44 (1991)), evaluated by one inverse real FFT per channel:

* grid: s_j = j h, j = 0 … n−1, n = ⌈L/h⌉ + 1 (covers at least [0, L]); the record is taken as
  one period P = n h, so the harmonics sit on the FFT frequencies Ω_k = 2π k / P,
  1 ≤ k < n/2 (the Nyquist bin π/h and the mean are left out);
* band: the Ω_k in [2π/λmax, 2π/λmin]; the band is split at the midpoints between them, and
  harmonic k carries the power P_k = ∫ S(Ω) dΩ of its piece (8-point Gauss–Legendre per piece),
  so Σ_k P_k = ∫_band S dΩ exactly up to quadrature error (≈ 1e-12 relative);
* channel c: x_c(s) = Σ_k √(2 P_k) cos(Ω_k s + φ_k), φ_k uniform on [0, 2π) from
  ``numpy.random.default_rng(seed)``, drawn for the four channels in :data:`CHANNELS` order
  (the channels are independent: the standard spectra give no cross-spectra).

Because the harmonics are orthogonal over the period, the record's mean square equals
Σ P_k = ∫_band S(Ω) dΩ exactly — not only in expectation — and its mean is zero. The
estimated PSD (Welch) fluctuates around S(Ω) inside the band and vanishes outside it.
Constraints: h ≤ λmin / 2 (Nyquist), L ≥ λmax (the longest wavelength must fit), and the
memory estimate (:data:`BYTES_PER_SAMPLE` × n) must not exceed :data:`MAX_SYNTHESIS_BYTES`.

Measured files (:func:`read_irregularities`)
--------------------------------------------
CSV, comma separated, one header line with exactly the columns
``distance_m, alignment_m, level_m, cross_level_m, gauge_m`` (any order), metres, the signs of
:mod:`raildyn.track.spectra` (alignment and gauge positive to the left / widened, level and
cross level positive up / left rail higher). Lines starting with ``#`` are comments. The
distance must increase with a uniform step: a step may differ from the mean step
(s_last − s_first)/(n − 1) by at most :data:`STEP_TOLERANCE` of it (rounding of the printed
values); the grid is then snapped to the exact uniform one. A file with a point farther than that
from the uniform grid s_first + i·h is
**refused** (not resampled), naming the line of the first step that differs from the median
step by more than that (a gap or an extra sample), or, for a grid that drifts by steps each
within it, the first line off the uniform grid: resample it explicitly before reading, so that
the interpolation used is the user's choice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..tabular import read_columns
from .spectra import CHANNELS, DEFAULT_BAND, check_band, resolve_spectrum

__all__ = ["Irregularities", "synthesise", "read_irregularities", "write_irregularities_csv",
           "welch_psd", "synthesis_grid", "CSV_COLUMNS", "MAX_SYNTHESIS_BYTES", "BYTES_PER_SAMPLE",
           "STEP_TOLERANCE"]

CSV_COLUMNS = ("distance_m", "alignment_m", "level_m", "cross_level_m", "gauge_m")
"""Columns of an irregularity CSV file, in the order :func:`write_irregularities_csv` writes."""

MAX_SYNTHESIS_BYTES = 512 * 2 ** 20
"""Largest memory estimate [bytes] :func:`synthesise` accepts (512 MiB)."""

BYTES_PER_SAMPLE = 64
"""Memory estimate per grid point [bytes]: distance and four channels (5 × 8 B), one complex
half spectrum (8 B per point) and the inverse-FFT work array (16 B)."""

STEP_TOLERANCE = 1e-3
"""Largest relative deviation of a file's distance from the uniform grid (fraction of the step)."""


@dataclass(frozen=True, eq=False)
class Irregularities:
    """Irregularity channels on a uniform distance grid.

    Attributes
    ----------
    distance : ndarray (n,)
        Distance s along the centre line [m], uniform step, increasing.
    alignment, level, cross_level, gauge : ndarray (n,)
        Channels [m] (see :mod:`raildyn.track.spectra` for the sign conventions).
    source : str
        Where they come from (spectrum name and seed, or file).
    """

    distance: np.ndarray
    alignment: np.ndarray
    level: np.ndarray
    cross_level: np.ndarray
    gauge: np.ndarray
    source: str = ""

    def __post_init__(self):
        s = np.asarray(self.distance, dtype=float)
        if s.ndim != 1 or s.size < 2:
            raise InputError("irregularities.distance", "needs at least two points")
        if not np.all(np.isfinite(s)):
            raise InputError("irregularities.distance", "holds non-finite values")
        step = np.diff(s)
        if np.any(step <= 0.0):
            k = int(np.argmax(step <= 0.0))
            raise InputError("irregularities.distance",
                             f"must increase; it does not after point {k} (s = {s[k]:g} m)")
        if np.ptp(step) > 1e-6 * max(step.mean(), 1e-12) + 1e-9:
            raise InputError("irregularities.distance", "must have a uniform step")
        object.__setattr__(self, "distance", s)
        for name in CHANNELS:
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != s.shape:
                raise InputError(f"irregularities.{name}",
                                 f"has {a.size} points, distance has {s.size}")
            if not np.all(np.isfinite(a)):
                k = int(np.argmax(~np.isfinite(a)))
                raise InputError(f"irregularities.{name}",
                                 f"holds a non-finite value at s = {s[k]:g} m")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        s.setflags(write=False)

    @property
    def step(self) -> float:
        """Distance step [m]."""
        return float(self.distance[1] - self.distance[0])

    @property
    def length(self) -> float:
        """Covered length [m]."""
        return float(self.distance[-1] - self.distance[0])

    def channels(self) -> np.ndarray:
        """The four channels stacked, shape (4, n) in :data:`CHANNELS` order [m]."""
        return np.vstack([getattr(self, name) for name in CHANNELS])

    def rails(self) -> dict[str, np.ndarray]:
        """Per-rail positions [m]: ``y_left, y_right`` (lateral, + left), ``z_left, z_right``."""
        return {"y_left": self.alignment + 0.5 * self.gauge,
                "y_right": self.alignment - 0.5 * self.gauge,
                "z_left": self.level + 0.5 * self.cross_level,
                "z_right": self.level - 0.5 * self.cross_level}

    def scaled(self, factor: float) -> "Irregularities":
        """The same irregularities with every channel multiplied by ``factor`` [-]."""
        f = float(factor)
        if not math.isfinite(f):
            raise InputError("scale", f"got {factor!r}; expected a finite number")
        if f == 1.0:
            return self
        src = f"{self.source}, scaled × {f:g}" if self.source else f"scaled × {f:g}"
        return Irregularities(self.distance, *(f * getattr(self, c) for c in CHANNELS),
                              source=src)

    def rms(self) -> dict[str, float]:
        """Root mean square of each channel over the record [m] (the channels have ≈ zero
        mean; the mean is not removed)."""
        return {c: float(np.sqrt(np.mean(np.square(getattr(self, c))))) for c in CHANNELS}

    def psd(self, segment_length: float | None = None):
        """Welch estimate of each channel's one-sided PSD in Ω: (Ω [rad/m], channel →
        S(Ω) [m²/(rad/m)]) — :func:`welch_psd`."""
        return welch_psd(self, segment_length)

    def to_dataset(self):
        """The channels as an :class:`xarray.Dataset` over ``distance`` (all in m)."""
        import xarray as xr

        data = {c: ("distance", getattr(self, c), {"units": "m"}) for c in CHANNELS}
        return xr.Dataset(data, coords={"distance": ("distance", self.distance,
                                                     {"units": "m"})},
                          attrs={"source": self.source})

    def plot(self, path=None):
        """The four channels versus distance — :func:`raildyn.plotting.irregularities.plot_channels`."""
        from ..plotting.irregularities import plot_channels

        return plot_channels(self, path=path)

    def plot_psd(self, spectrum=None, band=None, path=None):
        """Welch PSD of the channels against ``spectrum`` —
        :func:`raildyn.plotting.irregularities.plot_psd`."""
        from ..plotting.irregularities import plot_psd

        return plot_psd(self, spectrum=spectrum, band=band, path=path)

    def save_figures(self, out, spectrum=None, band=None) -> list[Path]:
        """Write ``irregularities.png`` and ``irregularities_psd.png`` into folder ``out``."""
        from ..plotting.irregularities import save_irregularity_figures

        return save_irregularity_figures(self, out, spectrum=spectrum, band=band)


def _positive(name: str, value, unit: str = "m") -> float:
    if isinstance(value, bool):
        raise InputError(name, f"got {value!r}; expected a number [{unit}] > 0")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(name, f"got {value!r}; expected a number [{unit}] > 0") from None
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(name, f"got {value!r}; expected a finite number [{unit}] > 0")
    return v


def _seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError("seed", f"got {seed!r}; expected an integer >= 0")
    return int(seed)


def synthesis_grid(length: float, step: float) -> int:
    """Number of grid points n = ⌈L/h⌉ + 1 of a synthesised record covering [0, L]."""
    return int(math.ceil(length / step - 1e-9)) + 1


def synthesise(spectrum, length: float, step: float, seed: int,
               wavelength_band=DEFAULT_BAND) -> Irregularities:
    """Random track irregularities of a standard spectrum, in the space domain.

    Method (module docstring): sum of harmonics on the record's FFT frequency grid with
    deterministic amplitudes √(2 P_k), P_k the band integral of S(Ω) around Ω_k, and uniform
    random phases; the mean square of each channel equals ∫_band S(Ω) dΩ.

    Parameters
    ----------
    spectrum : str or TrackSpectrum
        A name of :data:`raildyn.track.spectra.SPECTRUM_NAMES` (``"B176-high"``, ``"FRA-5"``…)
        or a :class:`raildyn.track.spectra.TrackSpectrum`.
    length : float
        Length L to cover [m], > 0 and ≥ λmax.
    step : float
        Distance step h [m], > 0 and ≤ λmin / 2.
    seed : int
        Seed of :func:`numpy.random.default_rng` (≥ 0): the same seed gives the same record.
    wavelength_band : (float, float)
        Wavelength band (λmin, λmax) [m], 0 < λmin < λmax (default 3–150 m, EN 13848-1 D1–D3).

    Returns
    -------
    Irregularities
        On s = 0, h, …, (n − 1) h with n = ⌈L/h⌉ + 1.

    Raises
    ------
    InputError
        Naming ``spectrum``, ``length``, ``step``, ``seed`` or ``wavelength_band``.
    """
    sp = resolve_spectrum(spectrum)
    length = _positive("length", length)
    step = _positive("step", step)
    seed = _seed(seed)
    lam_min, lam_max = check_band(wavelength_band)
    if step > 0.5 * lam_min * (1 + 1e-12):
        raise InputError("step", f"got {step:g} m; the shortest wavelength λmin = {lam_min:g} m "
                         f"needs step <= λmin/2 = {0.5 * lam_min:g} m (Nyquist)")
    if length < lam_max:
        raise InputError("length", f"got {length:g} m; the record must be at least as long as "
                         f"the longest wavelength λmax = {lam_max:g} m")
    n = synthesis_grid(length, step)
    need = BYTES_PER_SAMPLE * n
    if need > MAX_SYNTHESIS_BYTES:
        raise InputError("length", f"{length:g} m at step {step:g} m is {n} points, about "
                         f"{need / 2 ** 20:.0f} MiB; the limit is "
                         f"{MAX_SYNTHESIS_BYTES / 2 ** 20:.0f} MiB "
                         f"(at most {MAX_SYNTHESIS_BYTES // BYTES_PER_SAMPLE} points): use a "
                         "larger step or a shorter length")

    period = n * step
    d_omega = 2.0 * np.pi / period
    w_lo, w_hi = 2.0 * np.pi / lam_max, 2.0 * np.pi / lam_min
    k_max = (n - 1) // 2                          # highest bin strictly below Nyquist
    k = np.arange(int(math.ceil(w_lo / d_omega - 1e-9)),
                  min(int(math.floor(w_hi / d_omega + 1e-9)), k_max) + 1)
    k = k[k >= 1]
    if k.size == 0:
        raise InputError("length", f"got {length:g} m; no harmonic of the {period:g} m record "
                         f"falls in the band {lam_min:g}–{lam_max:g} m")
    omega = k * d_omega
    edges = np.concatenate([[w_lo], 0.5 * (omega[1:] + omega[:-1]), [w_hi]])
    x_gl, w_gl = np.polynomial.legendre.leggauss(8)
    half = 0.5 * np.diff(edges)
    nodes = (0.5 * (edges[1:] + edges[:-1]))[:, None] + half[:, None] * x_gl[None, :]

    rng = np.random.default_rng(seed)
    spectrum_half = np.zeros(n // 2 + 1, dtype=complex)
    channels = {}
    for name in CHANNELS:
        s_nodes = np.asarray(sp(name, nodes.ravel()), dtype=float).reshape(nodes.shape)
        power = half * (s_nodes @ w_gl)                 # P_k = ∫ S dΩ over piece k [m²]
        if np.any(~np.isfinite(power)) or np.any(power < 0.0):
            raise InputError("spectrum", f"{sp.name}: S({name}) is not finite and >= 0 over "
                             "the band")
        phase = rng.uniform(0.0, 2.0 * np.pi, size=k.size)
        spectrum_half[:] = 0.0
        spectrum_half[k] = 0.5 * n * np.sqrt(2.0 * power) * np.exp(1j * phase)
        channels[name] = np.fft.irfft(spectrum_half, n)
    distance = step * np.arange(n, dtype=float)
    return Irregularities(distance, **channels,
                          source=f"{sp.name}, seed {seed}, band {lam_min:g}-{lam_max:g} m, "
                                 f"step {step:g} m")


def welch_psd(irr: Irregularities, segment_length: float | None = None):
    """Welch estimate of the one-sided PSD of each channel, in Ω.

    :func:`scipy.signal.welch` (Hann window, 50 % overlap, mean removed per segment) gives the
    one-sided density S_n(n) [m²/(1/m)] over n [1/m]; it is converted to the convention of
    :mod:`raildyn.track.spectra`: Ω = 2π n, S(Ω) = S_n / (2π) [m²/(rad/m)].

    Parameters
    ----------
    irr : Irregularities
    segment_length : float, optional
        Welch segment length [m] (default: the smaller of the record and 1200 m, i.e. 8 periods
        of a 150 m wavelength).

    Returns
    -------
    omega : ndarray
        Ω [rad/m], from 0.
    psd : dict
        Channel → S(Ω) [m²/(rad/m)].
    """
    from scipy.signal import welch

    h = irr.step
    seg = min(irr.length, 1200.0) if segment_length is None else _positive(
        "segment_length", segment_length)
    nperseg = max(8, min(irr.distance.size, int(round(seg / h))))
    out = {}
    for name in CHANNELS:
        freq, pxx = welch(getattr(irr, name), fs=1.0 / h, window="hann", nperseg=nperseg)
        out[name] = pxx / (2.0 * np.pi)
    return 2.0 * np.pi * freq, out



def read_irregularities(path: str | Path) -> Irregularities:
    """Read measured irregularities from a CSV file (format: module docstring).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Irregularities
        With ``source`` = the file name.

    Raises
    ------
    InputError
        Path ``"line N"`` or ``"line N, column NAME"`` (N counted from 1, comments included)
        with ``source`` = the file: missing file, wrong or missing columns, a value that is not
        a finite number, a distance that does not increase or whose step is not uniform.
    """
    p = Path(path)
    data, lines, src = read_columns(p, CSV_COLUMNS, exact=True, unit="m")
    s = data[:, 0]
    ds = np.diff(s)
    bad = np.flatnonzero(ds <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        raise InputError(f"line {lines[i]}, column distance_m",
                         f"distance {s[i]:g} m does not increase (previous line "
                         f"{lines[i - 1]}: {s[i - 1]:g} m)", source=src)
    h = (s[-1] - s[0]) / (s.size - 1)
    dev = np.abs(s - (s[0] + h * np.arange(s.size)))
    if np.max(dev) > STEP_TOLERANCE * h:
        # name the first step that differs from the median step (a gap or an extra sample);
        # a grid that drifts by steps each within the tolerance is named by its deviation
        hm = float(np.median(ds))
        off = np.flatnonzero(np.abs(ds - hm) > STEP_TOLERANCE * hm)
        if off.size:
            i = int(off[0]) + 1
            raise InputError(f"line {lines[i]}, column distance_m",
                             f"non-uniform distance step: {s[i]:g} m follows {s[i - 1]:g} m "
                             f"(line {lines[i - 1]}), a step of {ds[i - 1]:g} m where the "
                             f"file's step is {hm:g} m (the median step; allowed: "
                             f"{STEP_TOLERANCE:g} of it); resample the file onto a uniform "
                             "grid first", source=src)
        i = int(np.argmax(dev > STEP_TOLERANCE * h))
        raise InputError(f"line {lines[i]}, column distance_m",
                         f"non-uniform distance step: {s[i]:g} m is {dev[i]:.3g} m off the "
                         f"uniform grid of the mean step {h:g} m (allowed: {STEP_TOLERANCE:g} "
                         "of the step); resample the file onto a uniform grid first",
                         source=src)
    distance = s[0] + h * np.arange(s.size)
    return Irregularities(distance, *(np.ascontiguousarray(data[:, j + 1])
                                      for j in range(len(CHANNELS))), source=p.name)


def write_irregularities_csv(irr: Irregularities, path: str | Path) -> Path:
    """Write ``irr`` as a CSV file that :func:`read_irregularities` reads back.

    Columns :data:`CSV_COLUMNS` (metres, signs of :mod:`raildyn.track.spectra`), one comment
    line with the source first; values with 10 significant digits (distance with 9 decimals).

    Returns
    -------
    Path
        The file written.
    """
    p = Path(path)
    if p.exists() and p.is_dir():
        raise InputError("csv", f"got {str(p)!r}; it is a folder, expected a file name")
    data = np.column_stack([irr.distance] + [getattr(irr, c) for c in CHANNELS])
    comment = (irr.source or "track irregularities").replace("\n", " ")
    try:
        with p.open("w", encoding="utf-8", newline="") as fh:
            fh.write(f"# {comment}; metres, signs as in raildyn.track.spectra\n")
            fh.write(",".join(CSV_COLUMNS) + "\n")
            np.savetxt(fh, data, delimiter=",", fmt=["%.9f"] + ["%.10g"] * len(CHANNELS))
    except OSError as exc:
        raise InputError("csv", f"cannot write {p}: {exc.strerror}") from None
    return p
