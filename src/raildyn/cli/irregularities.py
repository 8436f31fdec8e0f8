"""``raildyn irregularities``: synthesise track irregularities from a standard spectrum."""

from __future__ import annotations

import math

from ..errors import InputError
from ..track.irregularities import synthesise, write_irregularities_csv
from ..track.spec import load_track
from ..track.spectra import CHANNELS, DEFAULT_BAND, SPECTRUM_NAMES, band_variance
from ._common import output_dir, print_json

_OPTIONS = {"spectrum": "--spectrum", "length": "--length", "step": "--step", "seed": "--seed",
            "wavelength_band": "--band"}
"""API argument → CLI option, so that errors name what the user typed."""

_SYNTHESIS = ("spectrum", "length", "seed", "band")


def register(sub) -> None:
    p = sub.add_parser(
        "irregularities", help="synthesise track irregularities from a standard PSD "
                               "(CSV, r.m.s., PSD plots)",
        description=("Random track irregularities (alignment, level, cross level, gauge) of a "
                     "standard one-sided PSD by a sum of harmonics with random phases; the "
                     "r.m.s. of each channel equals the square root of the PSD integral over "
                     "the wavelength band. Spectra: " + ", ".join(SPECTRUM_NAMES) + "."))
    p.add_argument("--spectrum", help="standard spectrum name, e.g. B176-high")
    p.add_argument("--length", type=float, metavar="M", help="length to cover [m]")
    p.add_argument("--step", type=float, metavar="M", default=None,
                   help="distance step [m] (default 0.25)")
    p.add_argument("--seed", type=int, metavar="N", help="seed of the random phases")
    p.add_argument("--band", metavar="LMIN:LMAX", default=None,
                   help="wavelength band [m] (default 3:150, EN 13848-1 D1-D3)")
    p.add_argument("--track", metavar="FILE",
                   help="take the irregularities of a track file's [irregularities] table "
                        "instead of --spectrum/--length/--step/--seed/--band")
    p.add_argument("--csv", metavar="OUT",
                   help="write distance_m, alignment_m, level_m, cross_level_m, gauge_m")
    p.add_argument("--out", metavar="DIR",
                   help="folder for irregularities.png and irregularities_psd.png")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: r.m.s. and expected r.m.s. per channel [m]")
    p.set_defaults(func=run)


def parse_band(text: str | None) -> tuple[float, float]:
    """``"3:150"`` → (3.0, 150.0) [m]; None → the default band."""
    if text is None:
        return DEFAULT_BAND
    lo, sep, hi = text.partition(":")
    try:
        if not sep:
            raise ValueError
        return float(lo), float(hi)
    except ValueError:
        raise InputError("--band", f"got {text!r}; expected LMIN:LMAX in metres, e.g. 3:150") \
            from None


def _from_track(args):
    given = [f"--{k}" for k in _SYNTHESIS if getattr(args, k) is not None]
    if args.step is not None:
        given.append("--step")
    if given:
        raise InputError(given[0], "not allowed with --track (the track file's "
                         "[irregularities] table gives the settings)")
    track = load_track(args.track)
    spec = track.irregularity_spec
    if spec is None:
        raise InputError("--track", f"{args.track} has no [irregularities] table")
    band = None if spec.spectrum is None else (spec.wavelength_min, spec.wavelength_max)
    return track.irregularities, spec.spectrum, spec.seed, band, spec.scale


def _synthesise(args):
    missing = [f"--{k}" for k in ("spectrum", "length", "seed") if getattr(args, k) is None]
    if missing:
        raise InputError(missing[0], "missing; give --spectrum, --length and --seed (or "
                         "--track FILE)")
    band = parse_band(args.band)
    step = 0.25 if args.step is None else args.step
    try:
        irr = synthesise(args.spectrum, args.length, step, args.seed, band)
    except InputError as exc:
        if exc.path in _OPTIONS:
            raise InputError(_OPTIONS[exc.path], exc.message, exc.source) from None
        raise
    return irr, args.spectrum, args.seed, band, 1.0


def run(args) -> int:
    irr, name, seed, band, scale = _from_track(args) if args.track else _synthesise(args)
    rms = irr.rms()
    expected = None if name is None else {
        ch: scale * math.sqrt(band_variance(name, ch, band)) for ch in CHANNELS}
    out = output_dir(args.out)
    written = []
    if args.csv:
        written.append(write_irregularities_csv(irr, args.csv))
    if out is not None:
        written += irr.save_figures(out, spectrum=name, band=band)
    if args.json:
        print_json({"source": irr.source, "spectrum": name, "seed": seed,
                    "length_m": irr.length, "step_m": irr.step,
                    "band_m": None if band is None else list(band), "scale": scale,
                    "rms_m": rms, "expected_rms_m": expected,
                    "csv": str(args.csv) if args.csv else None,
                    "figures": [str(p) for p in written[1 if args.csv else 0:]]})
        return 0
    print(f"track irregularities: {irr.source}")
    print(f"{irr.distance.size} points, step {irr.step:g} m, s = {irr.distance[0]:g} … "
          f"{irr.distance[-1]:g} m")
    print(f"{'channel':<13}{'r.m.s. [mm]':>13}" + (f"{'expected r.m.s. [mm]':>22}"
                                                   if expected else ""))
    for ch in CHANNELS:
        line = f"{ch:<13}{rms[ch] * 1e3:13.4f}"
        if expected:
            line += f"{expected[ch] * 1e3:22.4f}"
        print(line)
    for p in written:
        print(f"wrote {p}")
    return 0
