"""``raildyn response TRAIN --speed V --track-psd NAME``: FRFs, response PSDs and r.m.s. of the
linear model's outputs to a standard track-irregularity spectrum (no time simulation)."""

from __future__ import annotations

from ..linear.response import response
from ..spec.vehicles import load
from ..track.spectra import SPECTRUM_NAMES
from ..errors import InputError
from ._common import add_overrides, emit, parse_overrides


def register(sub) -> None:
    p = sub.add_parser("response", help="response PSD and r.m.s. of carbody accelerations, "
                                        "wheel forces and strokes to a track PSD (linear)")
    p.add_argument("file", help="train description (TOML)")
    p.add_argument("--speed", type=float, required=True, help="speed V [m/s]; the linear "
                                                              "model must be stable there")
    p.add_argument("--track-psd", default="B176-high", metavar="NAME", choices=SPECTRUM_NAMES,
                   help=f"irregularity spectrum: {', '.join(SPECTRUM_NAMES)} "
                        "(default B176-high)")
    p.add_argument("--band", metavar="LMIN:LMAX",
                   help="wavelength band [m] of the irregularities, e.g. 3:150 (EN 13848 "
                        "D1-D3); default: the whole spectrum over the frequency range")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="folder for response.nc and PNG figures")
    add_overrides(p)
    p.set_defaults(func=run)


def run(args) -> int:
    system = load(args.file, parse_overrides(args.overrides))
    result = response(system, args.speed, track_psd=args.track_psd,
                      wavelength_band=_band(args.band))

    def write(out):
        from ..plotting.response import save_response_figures
        return [result.to_netcdf(out / "response.nc")] + save_response_figures(result, out)

    return emit(args, result, write, table=result.summary())


def _band(text: str | None):
    if text is None:
        return None
    lo, sep, hi = text.partition(":")
    try:
        return float(lo), float(hi)
    except ValueError:
        raise InputError("--band", f"got {text!r}; expected LMIN:LMAX in m, e.g. 3:150"
                         ) from None
