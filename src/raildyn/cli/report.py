"""``raildyn report RESULT_DIR... -o report.html``: one self-contained HTML report."""

from __future__ import annotations

import sys

from ..report import write_report
from ._common import print_json


def register(sub) -> None:
    p = sub.add_parser("report", help="self-contained HTML report of result folders")
    p.add_argument("dirs", nargs="+", metavar="RESULT_DIR",
                   help="folders written by raildyn modes/stability/simulate/study --out")
    p.add_argument("-o", "--output", required=True, help="HTML file to write")
    p.add_argument("--train", help="train description to tabulate (default: a train TOML in "
                                   "the folders, or the study's train)")
    p.add_argument("--title", default="raildyn report", help="report title")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    skipped = []

    def on_skip(folder, message):
        skipped.append(str(folder))
        print(f"raildyn report: {message}", file=sys.stderr)

    path = write_report(args.dirs, args.output, train=args.train, title=args.title,
                        on_skip=on_skip)
    if args.json:
        print_json({"report": str(path), "bytes": path.stat().st_size, "skipped": skipped})
    else:
        print(f"wrote {path}")
    return 0
