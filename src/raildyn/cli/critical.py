"""``raildyn critical-speed FILE --method ramp|bifurcation --speeds START:STOP:STEP``:
nonlinear critical speed of a rig or a train (thesis §3.5.1.1), compared with the linear one."""

from __future__ import annotations

import sys

from ..errors import InputError
from ..linear.stability import parse_speed_range
from ..spec.vehicles import load
from ._common import add_overrides, emit, parse_overrides


def register(sub) -> None:
    p = sub.add_parser("critical-speed", help="nonlinear critical speed: deceleration ramp or "
                       "bifurcation diagram (limit-cycle amplitude versus speed)")
    p.add_argument("file", help="rig or train description (TOML)")
    p.add_argument("--track", help="track circuit for a train (default: a long straight "
                   "UIC60 1:40 track)")
    p.add_argument("--method", required=True, choices=("ramp", "bifurcation"),
                   help="ramp: decelerate from STOP to START after a disturbance; "
                   "bifurcation: fixed-speed runs from a small and a large disturbance")
    p.add_argument("--speeds", required=True, metavar="START:STOP:STEP",
                   help="speeds [m/s]; for the ramp STOP is the start speed, START the end "
                   "speed and STEP the speed step of a train's fixed-speed segments")
    p.add_argument("--contact", choices=("table", "joly"), default="table",
                   help="contact model of the nonlinear model (default table)")
    p.add_argument("--creep-law", default=None, help="creep law name for every wheel "
                   "(default shen-hedrick-elkins, or the train's [nonlinear] creep_law with its "
                   "[nonlinear.creep_laws])")
    p.add_argument("--t-end", type=float, default=10.0,
                   help="simulated time per bifurcation run [s] (default 10)")
    p.add_argument("--amplitudes", default="0.0005,0.006", metavar="SMALL,LARGE",
                   help="initial lateral disturbances of the bifurcation runs [m]")
    p.add_argument("--deceleration", type=float, default=1.0,
                   help="ramp deceleration [m/s^2] (default 1)")
    p.add_argument("--disturbance", type=float, default=0.006,
                   help="ramp initial lateral disturbance [m] (default 0.006)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes for the bifurcation runs (default: CPUs)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", help="folder for the NetCDF result and the PNG figure")
    add_overrides(p)
    p.set_defaults(func=run)


def _amplitudes(text: str) -> tuple[float, float]:
    try:
        a = tuple(float(x) for x in text.split(","))
    except ValueError:
        a = ()
    if len(a) != 2:
        raise InputError("--amplitudes", f"got {text!r}; expected SMALL,LARGE in m, "
                         "e.g. 0.0005,0.006")
    return a


def run(args) -> int:
    from ..nonlinear_stability import bifurcation_diagram, ramp_critical_speed
    system = load(args.file, parse_overrides(args.overrides))
    speeds = parse_speed_range(args.speeds)
    common = dict(track=args.track, contact=args.contact, creep_law=args.creep_law)
    if args.method == "bifurcation":
        result = bifurcation_diagram(system, speeds, _amplitudes(args.amplitudes),
                                     t_end=args.t_end, workers=args.workers,
                                     scheduler=args.scheduler,
                                     progress=sys.stderr.isatty(), **common)
    else:
        if args.workers is not None or args.scheduler is not None:
            raise InputError("--workers", "the ramp is one run; --workers and --scheduler "
                             "apply to --method bifurcation")
        step = float(speeds[1] - speeds[0])
        result = ramp_critical_speed(system, float(speeds[-1]), float(speeds[0]),
                                     deceleration=args.deceleration,
                                     disturbance=args.disturbance, speed_step=step, **common)

    def write(out):
        name = f"critical_speed_{args.method}"
        nc = result.to_netcdf(out / f"{name}.nc")
        png = out / f"{name}.png"
        result.plot().savefig(png, dpi=110)
        return [nc, png]

    return emit(args, result, write)
