"""``raildyn stability FILE --speeds START:STOP:STEP``: root locus and critical speed."""

from __future__ import annotations

import sys

from ..linear.stability import parse_speed_range, stability
from ..spec.vehicles import load
from ._common import Progress, add_overrides, emit, parse_overrides


def register(sub) -> None:
    p = sub.add_parser("stability", help="root locus over speed and linear critical speed")
    p.add_argument("file", help="train or rig description (TOML)")
    p.add_argument("--speeds", required=True, metavar="START:STOP:STEP",
                   help="speed range [m/s], e.g. 10:150:1")
    p.add_argument("--tolerance", type=float, default=0.1,
                   help="critical speed refined to this [m/s] (default 0.1)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="folder for stability.nc and PNG figures")
    add_overrides(p)
    p.set_defaults(func=run)


def run(args) -> int:
    system = load(args.file, parse_overrides(args.overrides))
    speeds = parse_speed_range(args.speeds)
    progress = Progress("speeds", enabled=sys.stderr.isatty())
    result = stability(system, speeds, tolerance=args.tolerance, progress=progress)

    def write(out):
        from ..plotting.modal import save_stability_figures
        return [result.to_netcdf(out / "stability.nc")] + save_stability_figures(result, out)

    return emit(args, result, write)
