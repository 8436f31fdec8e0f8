"""``raildyn assess TRAIN --track TRACK --speeds ...``: EN 14363-style running-safety and
ride quantities of nonlinear runs over a (possibly irregular) track, with limits and verdicts."""

from __future__ import annotations

import sys

from ..spec.vehicles import load
from ._common import add_overrides, emit, parse_overrides

#: Exit status of ``--exit-code`` when the assessment does not pass (1 and 2 are the
#: command line's own failures: a run-time failure, an input error).
NOT_PASSED = 3


def register(sub) -> None:
    p = sub.add_parser("assess", help="EN 14363-style assessment: nonlinear runs over a track "
                       "at several speeds, safety and ride quantities against their limits")
    p.add_argument("train", help="train description (TOML): an articulated (Talgo) set "
                   "or a consist")
    p.add_argument("--track", required=True, help="track circuit (TOML), e.g. with an "
                   "[irregularities] table")
    p.add_argument("--speeds", required=True, metavar="V[,V...]|START:STOP:STEP",
                   help="speeds [m/s]: a comma-separated list or START:STOP:STEP")
    p.add_argument("--output-rate", type=float, default=200.0,
                   help="output rate of the runs [Hz] (default 200; at least 50)")
    p.add_argument("--creep-law", default=None, help="creep law name for every wheel "
                   "(default: the train's, per wheel where it gives [nonlinear.creep_laws])")
    p.add_argument("--alpha", type=float, default=1.0,
                   help="Prud'homme factor alpha of the (sum Y)2m limit: 1 passenger "
                        "(default), 0.85 freight")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="folder for assessment.nc, the runs' NetCDF files and "
                   "assessment.png")
    p.add_argument("--exit-code", action="store_true",
                   help=f"exit with status {NOT_PASSED} when the assessment does not pass (a "
                   "limit exceeded, a run stopped by a running-safety event, or a speed not "
                   "assessed), for scripts; without it the status is 0 whenever the "
                   "assessment ran")
    add_overrides(p)
    p.set_defaults(func=run)


def _speeds(text: str):
    from ..errors import InputError
    if ":" in text:
        return text
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError("--speeds", f"got {text!r}; expected V[,V...] or START:STOP:STEP "
                         "in m/s") from None


def run(args) -> int:
    from ..assessment import assess
    train = load(args.train, parse_overrides(args.overrides))
    result = assess(train, args.track, _speeds(args.speeds), output_rate=args.output_rate,
                    creep_law=args.creep_law, alpha=args.alpha,
                    progress=sys.stderr.isatty() and not args.json)
    rc = emit(args, result, result.save_figures)
    return NOT_PASSED if args.exit_code and not result.passed else rc
