"""Run the benchmarks: ``python benchmarks/run.py NAME [--json] [--quick]``.

NAME is one of ``modal``, ``stability``, ``contact``, ``simulate``, ``study``, ``optimise``,
``response``, ``assembly``, ``topology`` or ``all``.
Each benchmark reports times as ratios against a baseline measured in the same process, so the
numbers mean the same on any machine. ``--quick`` runs the cheap ones with fewer repeats (CI
runs it so that the benchmarks cannot rot).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def _contact(quick: bool) -> list[dict]:
    out = []
    for mod in ("contact_geometry", "contact_creep"):
        try:
            out.append(importlib.import_module(mod).run())
        except ModuleNotFoundError as exc:
            out.append({"name": mod, "error": f"not available: {exc}"})
    return out


def _linear(name):
    def run(quick: bool):
        import linear
        fn = getattr(linear, name)
        return [fn(repeat=3) if quick else fn()]
    return run


def _module(mod: str):
    def run(quick: bool):
        try:
            m = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            return [{"name": mod, "error": f"not available: {exc}"}]
        res = m.run(quick=quick) if "quick" in m.run.__code__.co_varnames else m.run()
        return res if isinstance(res, list) else [res]
    return run


BENCHMARKS = {
    "modal": _linear("modal"),
    "stability": _linear("stability"),
    "contact": _contact,
    "simulate": _module("simulate"),
    "study": _module("study"),
    "optimise": _module("optimise"),
    "response": _module("response"),
    "assembly": _module("assembly"),
    "topology": _module("topology"),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name", choices=sorted(BENCHMARKS) + ["all"])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args(argv)
    names = sorted(BENCHMARKS) if args.name == "all" else [args.name]
    results = {}
    for name in names:
        results[name] = BENCHMARKS[name](args.quick)
    if args.json:
        print(json.dumps(results, indent=1))
    else:
        for name, rows in results.items():
            for row in rows:
                print(name, ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                      for k, v in row.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
