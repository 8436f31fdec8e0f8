"""``raildyn contact``: rigid contact geometry tables of a wheelset and EN 15302 conicity."""

from __future__ import annotations

import numpy as np

from pathlib import Path

from ..contact.conicity import analyse_contact
from ..contact.profiles import SHIPPED_PROFILES
from ..errors import InputError
from ._common import print_json


def register(subparsers) -> None:
    shipped = ", ".join(SHIPPED_PROFILES)
    p = subparsers.add_parser(
        "contact",
        help="contact geometry tables (w, theta, gamma, r, e) and equivalent conicity",
        description=("Rigid wheel-rail contact over the wheelset lateral displacement u "
                     "(positive towards the left rail; yaw neglected as in thesis 5.3.2), and the "
                     "EN 15302 equivalent conicity from the resulting delta r. SI units. "
                     f"Profiles: a file (.prw .prr .ban .dat .csv) or a shipped name ({shipped})."))
    p.add_argument("--wheel", required=True, metavar="FILE", help="left wheel profile")
    p.add_argument("--wheel-right", metavar="FILE", help="right wheel profile (default: --wheel)")
    p.add_argument("--rail", required=True, metavar="FILE", help="left rail profile")
    p.add_argument("--rail-right", metavar="FILE", help="right rail profile (default: --rail)")
    p.add_argument("--gauge", type=float, required=True, metavar="M",
                   help="track gauge [m] at --gauge-depth below the top of rail, e.g. 1.435")
    p.add_argument("--gauge-depth", type=float, default=0.014, metavar="M",
                   help="depth of the gauge measurement below the top of rail [m] (default 0.014)")
    p.add_argument("--r0", type=float, required=True, metavar="M",
                   help="wheel radius at the taping line [m], e.g. 0.46")
    p.add_argument("--r0-right", type=float, metavar="M", help="right wheel radius [m] (default --r0)")
    p.add_argument("--flange-back", type=float, default=1.360, metavar="M",
                   help="flange-back distance [m] (default 1.360)")
    p.add_argument("--inclination", default=None, metavar="none|1/20|1/40",
                   help="target rail inclination: the rail is rotated by the difference from "
                        "the inclination it already has, so 1/40 leaves the shipped UIC60 "
                        "(already canted 1:40) unchanged and 'none' un-cants it; a rail file of "
                        "unknown inclination is taken as upright and rotated by the full value "
                        "(default: use the rail profile as it is)")
    p.add_argument("--units", choices=("mm", "m"), default=None,
                   help="length unit of plain y,z .csv/.txt profile files without a unit "
                        "header (e.g. y_mm,z_mm)")
    p.add_argument("--z-axis", choices=("up", "down"), default=None,
                   help="direction of the z column of plain y,z .csv/.txt profile files")
    p.add_argument("--umax", type=float, default=0.015, metavar="M",
                   help="table range +-umax [m] (default 0.015); a range reaching beyond "
                        "flange climb is refused")
    p.add_argument("--du", type=float, default=5e-5, metavar="M",
                   help="table step [m] (default 5e-5)")
    p.add_argument("--no-roll", action="store_true",
                   help="hold the wheelset roll at zero: each wheel lowered onto its own rail, "
                        "as the EN 15302 Annex E reference Δr functions are computed")
    p.add_argument("--json", action="store_true", help="print the tables and conicity as JSON")
    p.add_argument("--out", metavar="DIR", help="write contact_table.nc and PNG plots into DIR")
    p.set_defaults(func=run)


def run(args) -> int:
    out = None
    if args.out is not None:
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise InputError("--out", f"got {args.out!r}; it exists and is not a folder")
    try:
        res = analyse_contact(args.wheel, args.rail, wheel_right=args.wheel_right,
                              rail_right=args.rail_right, gauge=args.gauge, r0_left=args.r0,
                              r0_right=args.r0_right, flange_back=args.flange_back,
                              inclination=args.inclination, gauge_depth=args.gauge_depth,
                              u_max=args.umax, du=args.du, roll=not args.no_roll,
                              units=args.units, z_axis=args.z_axis)
    except InputError as exc:
        opt = {"u_max": "--umax", "gauge": "--gauge", "units": "--units", "z_axis": "--z-axis",
               "flange_back": "--flange-back", "r0_left": "--r0", "r0_right": "--r0-right",
               "du": "--du", "gauge_depth": "--gauge-depth"}.get(exc.path)
        if opt is None:
            raise
        raise InputError(opt, exc.message, getattr(exc, "source", None)) from None
    # the folder is created only now, after a successful analysis
    written = res.write(out) if out is not None else []
    if args.json:
        print_json(res.to_json_dict())
        return 0
    t = res.table
    s = res.summary()
    a = t.attrs
    print(f"contact geometry: wheels {a['wheel_left']}/{a['wheel_right']} on rails "
          f"{a['rail_left']}/{a['rail_right']}, gauge {a['gauge']:.5g} m, r0 "
          f"{a['r0_left']:.4g}/{a['r0_right']:.4g} m, flange back {a['flange_back']:.4g} m, "
          f"rail inclination: {_inclination_label(args.inclination, a)}")
    print(f"{'u [mm]':>8}{'dr [mm]':>10}{'gamma_L':>9}{'gamma_R':>9}{'r_L [mm]':>10}"
          f"{'r_R [mm]':>10}{'theta [mrad]':>14}{'w [mm]':>9}")
    step = max(1, int(round(1e-3 / (t.u[1] - t.u[0]))))
    for i in range(0, t.u.size, step):
        d = t.data
        print(f"{t.u[i] * 1e3:8.2f}{d['delta_r'][i] * 1e3:10.3f}{d['contact_angle_left'][i]:9.4f}"
              f"{d['contact_angle_right'][i]:9.4f}{d['rolling_radius_left'][i] * 1e3:10.3f}"
              f"{d['rolling_radius_right'][i] * 1e3:10.3f}{d['theta'][i] * 1e3:14.4f}"
              f"{d['w'][i] * 1e3:9.4f}")
    print("delta r at " + ", ".join(f"{k}: {v * 1e3:.3f} mm" for k, v in s["delta_r_at_m"].items()))
    for side in ("left", "right"):
        jumps = ", ".join(f"{u * 1e3:.2f}" for u in s["jumps_m"][side]) or "none"
        onset = s["flange_contact_onset_m"][side]
        print(f"{side} wheel: contact jumps at u = {jumps} mm; flange contact from u = "
              f"{onset * 1e3:.2f} mm" if np.isfinite(onset) else
              f"{side} wheel: contact jumps at u = {jumps} mm; no flange contact in the table")
    for side in ("left", "right"):
        ranges = s["two_point_contact_m"][side]
        parts = []
        for lo, hi in ranges:
            a, b = f"{lo * 1e3:.2f}", f"{hi * 1e3:.2f}"
            parts.append(a if a == b else f"{a} to {b}")
        text = ", ".join(parts) or "none"
        print(f"{side} wheel: two-point contact at u = {text} mm")
    c = res.conicity
    print("equivalent conicity (EN 15302): " + ", ".join(
        f"{a * 1e3:.0f} mm: {g:.3f}" for a, g in zip(c.amplitude, c.tan_gamma_e)
        if abs(a * 1e3 - round(a * 1e3)) < 1e-9))
    for p in written:
        print(f"wrote {p}")
    return 0


def _inclination_label(requested, attrs) -> str:
    """The rail inclination used, and where it came from, once if both rails agree."""
    def one(side):
        own, used = attrs[f"rail_inclination_own_{side}"], attrs[f"rail_inclination_{side}"]
        if requested is None:
            return ("unknown (the profile used as drawn)" if used == "unknown"
                    else f"{used} (the profile's own)")
        if own == "unknown":
            return f"{used} (requested; the profile, of unknown inclination, taken as upright)"
        if own == used:
            return f"{used} (requested; the profile's own, unchanged)"
        if used == "none":
            return f"none (requested; the profile un-canted from {own})"
        return f"{used} (requested; the profile rotated from {own})"
    left, right = one("left"), one("right")
    return left if left == right else f"left {left}, right {right}"
