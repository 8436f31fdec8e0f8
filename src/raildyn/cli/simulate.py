"""``raildyn simulate TRAIN --track TRACK (--speed V | --alat A)``: nonlinear time simulation."""

from __future__ import annotations

import sys

from ..errors import InputError
from ..simulation import simulate
from ..spec.vehicles import load
from ..track.spec import load_track
from ._common import add_overrides, output_dir, parse_overrides, print_json


def register(sub) -> None:
    p = sub.add_parser("simulate", help="nonlinear time simulation of a train on a track "
                                        "circuit (safety and comfort maxima)")
    p.add_argument("file", help="train description (TOML)")
    p.add_argument("--track", required=True, help="track circuit (TOML)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--speed", type=float, help="speed V [m/s]")
    g.add_argument("--alat", type=float,
                   help="target uncompensated acceleration in the arc a_nc [m/s^2] (eq. 5.27)")
    p.add_argument("--t-end", type=float, default=None,
                   help="simulated time [s] (default: until the train reaches the track end)")
    p.add_argument("--method", default="cvode", help="cvode (default) or lsoda")
    p.add_argument("--output-rate", type=float, default=100.0, help="output points per s [Hz]")
    p.add_argument("--creep-law", default=None,
                   help="creep law name for every wheel (default: the train's [nonlinear] "
                        "creep_law, with [nonlinear.creep_laws] for the wheels it names)")
    p.add_argument("--contact", default="table", help="table (profiles) or joly (linear)")
    p.add_argument("--kernel", default=None,
                   help="nonlinear kernel of a Talgo set: talgo (default) or topology; a "
                        "consist runs on topology only")
    p.add_argument("--out", help="folder for simulation.nc, the PNG figures and the "
                                  "circuit plot track.png")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--stop-prudhomme", action="store_true",
                   help="stop when a running gear's |sum Y| exceeds 10 kN + P/3 (Prud'homme)")
    p.add_argument("--stop-delta-q", type=float, default=None, metavar="RATIO",
                   help="stop when a wheel's unloading dQ/Q reaches RATIO, e.g. 0.6")
    add_overrides(p)
    p.set_defaults(func=run)


_OPTIONS = {"speed": "--speed", "alat": "--alat", "t_end": "--t-end", "method": "--method",
            "output_rate": "--output-rate", "creep_law": "--creep-law", "contact": "--contact",
            "kernel": "--kernel"}
"""API argument → CLI option, so that errors name what the user typed."""


def run(args) -> int:
    train = load(args.file, parse_overrides(args.overrides))
    track = load_track(args.track)
    try:
        sim = simulate(train, track, speed=args.speed, alat=args.alat, t_end=args.t_end,
                       method=args.method, output_rate=args.output_rate,
                       creep_law=args.creep_law, contact=args.contact, kernel=args.kernel,
                       events={"prudhomme": args.stop_prudhomme,
                               "delta_q_limit": args.stop_delta_q},
                       progress=not (args.quiet or args.json) and sys.stderr.isatty())
    except InputError as exc:
        if exc.path == "speed" and args.alat is not None:
            # the speed was derived from --alat (eq. 5.27): the error is about --alat
            raise InputError("--alat", f"{args.alat:g} m/s^2 sets the speed: {exc.message}",
                             exc.source) from None
        if exc.path == "events.delta_q_limit":
            raise InputError("--stop-delta-q", exc.message, exc.source) from None
        if exc.path in _OPTIONS:
            text = (exc.message.replace("t_end", "--t-end")
                    .replace("output_rate", "--output-rate"))
            raise InputError(_OPTIONS[exc.path], text, exc.source) from None
        raise
    out = output_dir(args.out)
    written = []
    if out is not None:
        from ..plotting.track import plot_track
        written = [sim.to_netcdf(out / "simulation.nc")] + sim.save_figures(out)
        plot_track(track, path=out / "track.png")
        written.append(out / "track.png")
    if args.json:
        s = sim.summary()
        print_json({**{k: s[k] for k in ("speed", "simulated_s", "wall_s", "status",
                                          "message", "max", "units")},
                    "limits": {k: v["limit"] for k, v in s["where"].items() if "limit" in v},
                    "where": s["where"]})
    else:
        print(sim.table())
        for p in written:
            print(f"wrote {p}")
    return 0
