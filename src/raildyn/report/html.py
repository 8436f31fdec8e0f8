"""A self-contained HTML report of result folders (docs/design.md §7.7).

``build_report(["out/modes", "out/study"])`` looks in each folder for what the CLI commands
write — ``modes.nc`` (``raildyn modes --out``), ``stability.nc`` (``raildyn stability --out``),
``study.nc`` (``raildyn study --out``), ``assessment.nc`` (``raildyn assess --out``),
``critical_speed_*.nc`` (``raildyn critical-speed --out``), ``optimise.nc`` (``raildyn
optimise --out``), a response NetCDF (``raildyn response --out``), a simulation NetCDF (any
``*.nc`` with a ``time`` dimension, e.g. from ``raildyn simulate --out``) — and a train
description (``--train FILE``, a train TOML in the folder, or the ``train`` attribute of a
study), and writes one HTML file:
plots inlined as base64 PNG, mode-shape animations as inline SVG driven by a few lines of
JavaScript (no CDN, no network: it opens offline) — for a topology model every body a box in
plan and side view moved by its complex motion over one period (``raildyn.results.bodies``).
"""

from __future__ import annotations

import base64
import html
import io
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..errors import InputError
from ..indicators.safety import DELTA_Q_LIMIT, SAFETY_STOPS
from ..spec.reference import field_unit

__all__ = ["build_report", "write_report", "ReportInputs", "collect"]

# DELTA_Q_LIMIT: reference limit for the wheel unloading ΔQ/Q (EN 14363 quasi-static twist test);
# Y/Q and ΣY are compared with the Nadal and Prud'homme limits stored in the dataset itself.


@dataclass
class ReportInputs:
    modes: list[tuple[Path, Any]] = field(default_factory=list)
    stability: list[tuple[Path, Any]] = field(default_factory=list)
    studies: list[tuple[Path, Any]] = field(default_factory=list)
    simulations: list[tuple[Path, Any]] = field(default_factory=list)
    critical: list[tuple[Path, Any]] = field(default_factory=list)
    assessments: list[tuple[Path, Any]] = field(default_factory=list)
    optimisations: list[tuple[Path, Any]] = field(default_factory=list)
    responses: list[tuple[Path, Any]] = field(default_factory=list)
    trains: list[Path] = field(default_factory=list)
    skipped: list[Path] = field(default_factory=list)
    """Folders in which no result the report shows was found."""

    def count(self) -> int:
        """How many results were found."""
        return sum(len(x) for x in (self.modes, self.stability, self.studies, self.simulations,
                                    self.critical, self.assessments, self.optimisations,
                                    self.responses))


LOOKS_FOR = ("modes.nc, stability.nc, study.nc, assessment.nc (raildyn assess), "
             "critical_speed_*.nc (raildyn critical-speed), optimise.nc (raildyn optimise), "
             "response*.nc (raildyn response) or a simulation .nc (raildyn simulate)")
"""What the report looks for in a result folder (in its messages)."""


def collect(folders: Iterable[str | Path], train: str | Path | None = None) -> ReportInputs:
    """Find the results in ``folders`` (see the module docstring)."""
    found = ReportInputs()
    for f in folders:
        folder = Path(f)
        if not folder.is_dir():
            raise InputError("RESULT_DIR", f"got {str(f)!r}; not a folder")
        before = found.count()
        for nc in sorted(folder.glob("*.nc")):
            ds = _read_result(nc)
            title = ds.attrs.get("title", "")
            if title.startswith("raildyn modes"):
                found.modes.append((nc, ds))
            elif title.startswith("raildyn stability"):
                found.stability.append((nc, ds))
            elif title.startswith("raildyn study"):
                found.studies.append((nc, ds))
                t = Path(ds.attrs.get("train", ""))
                if t.is_file() and t not in found.trains:
                    found.trains.append(t)
            elif title.startswith("raildyn assess"):
                found.assessments.append((nc, ds))
            elif title.startswith("raildyn optimise"):
                found.optimisations.append((nc, ds))
            elif "track_psd" in ds.attrs and "rms" in ds and "output" in ds.dims:
                found.responses.append((nc, ds))
            elif ds.attrs.get("method") in ("bifurcation", "ramp"):
                found.critical.append((nc, ds))
            elif "time" in ds.dims and "speed" in ds.attrs and "status" in ds.attrs:
                found.simulations.append((nc, ds))
            elif nc.name in _RESULT_NAMES:
                raise InputError(str(nc), "a NetCDF file that raildyn did not write (no "
                                 "raildyn title or simulation attributes); expected the "
                                 f"{nc.stem} result of 'raildyn {_RESULT_NAMES[nc.name]} --out'")
        for toml in sorted(folder.glob("*.toml")):
            if _is_description(toml) and toml not in found.trains:
                found.trains.append(toml)
        if found.count() == before:
            found.skipped.append(folder)
    if train is not None:
        t = Path(train)
        if not t.is_file():
            raise InputError("--train", f"file not found: {t}")
        found.trains.insert(0, t)
    if not found.count():
        raise InputError("RESULT_DIR", f"no results found ({LOOKS_FOR}) in "
                         + ", ".join(str(f) for f in folders))
    return found


# file names that raildyn's --out writes, and the command that writes each
_RESULT_NAMES = {"modes.nc": "modes", "stability.nc": "stability", "study.nc": "study",
                 "simulation.nc": "simulate"}


def _read_result(path: Path):
    """A result NetCDF file, or an :class:`InputError` naming it when it cannot be read."""
    import xarray as xr
    try:
        return xr.load_dataset(path)
    except (OSError, ValueError, RuntimeError, KeyError, TypeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(str(path), f"not a readable NetCDF result file ({reason[:200]})"
                         ) from None


def _is_description(path: Path) -> bool:
    from ..spec.schema import read_toml
    try:
        data = read_toml(path)
    except InputError:
        return False
    return "composition" in data or "rig" in data


# ----------------------------------------------------------------------------------------------
# pieces

def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    data = base64.b64encode(buf.getvalue()).decode()
    return f'<img class="plot" alt="plot" src="data:image/png;base64,{data}">'


def _pngs_beside(path: Path, pattern: str) -> str:
    """The PNG figures written beside a result file (``pattern`` in its folder), inlined."""
    return "".join(f"<img class='plot' alt='{_esc(p.name)}' src='data:image/png;base64,"
                   f"{base64.b64encode(p.read_bytes()).decode()}'>"
                   for p in sorted(path.parent.glob(pattern)))


def _esc(x) -> str:
    return html.escape(str(x))


def _table(head: list[str], rows: list[list[Any]], cls: str = "") -> str:
    th = "".join(f"<th>{_esc(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{_esc(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table class="{cls}"><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>'


def _flatten(d, prefix=""):
    for k, v in d.items():
        p = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from _flatten(v, p)
        else:
            yield p, v


def _train_section(path: Path) -> str:
    from ..spec.vehicles import load        # any description: consist, Talgo set, rig
    desc = load(path)
    rows = []
    for p, v in _flatten(dict(desc.raw)):
        unit, doc = field_unit(p)
        rows.append([p, v if not isinstance(v, list) else ", ".join(map(str, v)),
                     unit if unit not in ("-", "") else "", doc])
    n_cars = getattr(desc, "n_cars", None)
    head = (f"<p><b>{_esc(desc.name)}</b> — {_esc(path.name)}"
            + (f", {n_cars} cars, {n_cars + 1} running gears" if n_cars else "") + "</p>")
    return head + _table(["field", "value", "unit", "meaning"], rows, "desc")


def _lengths(trains: list[Path], n_joints: int) -> np.ndarray | None:
    from ..spec.train import load
    for t in trains:
        try:
            d = load(t)
        except Exception:
            continue
        cars = getattr(d, "cars", None)
        if cars is not None and len(cars) + 1 == n_joints:
            return np.array([c.length for c in cars])
    return None


def _mode_data(ds, trains: list[Path], n_modes: int = 6) -> tuple[list[dict], str]:
    """Shapes of the least-damped oscillatory modes for the animation."""
    names = [str(c) for c in ds["coordinate"].values]
    shape = ds["shape_real"].values + 1j * ds["shape_imag"].values
    freq = ds["frequency"].values
    zeta = ds["damping_ratio"].values
    imag = ds["eigenvalue_imag"].values
    cand = np.flatnonzero((imag > 0) & (freq > 1e-3))
    chosen = cand[np.argsort(zeta[cand])][:n_modes]
    ys = [i for i, n in enumerate(names) if n[0] == "y" and n[1:].isdigit()]
    kind = "train" if ys else ("rig" if names == ["u", "psi"] else "other")
    out = []
    from ..results.bodies import BodyShapes
    bodies = BodyShapes.from_dataset(ds)
    if bodies is not None:
        return [_body_record(bodies, int(m), ds) for m in chosen], ""
    if kind == "train":
        n = len(ys)
        lengths = _lengths(trains, n)
        x = np.concatenate([[0.0], np.cumsum(lengths)]) if lengths is not None \
            else np.arange(n, dtype=float)
        idx = {nm: i for i, nm in enumerate(names)}
        zs = [idx.get(f"z{j + 1}") for j in range(n)]
        us = [idx.get(f"u{j + 1}") for j in range(n)]
        for m in chosen:
            s = shape[:, m]
            pack = lambda sel: ([float(v) for v in np.real(s[sel])],
                                [float(v) for v in np.imag(s[sel])])
            rec = {"x": x.tolist(), "y": pack(ys),
                   "label": str(ds["label"].values[m]), "f": float(freq[m]),
                   "zeta": float(zeta[m])}
            if all(z is not None for z in zs):
                rec["z"] = pack(zs)
            if all(u is not None for u in us):
                rec["u"] = pack(us)
            out.append(rec)
        note = "" if lengths is not None else " (articulation spacing not known: unit spacing)"
    elif kind == "rig":
        for m in chosen:
            s = shape[:, m]
            out.append({"rig": [[float(s[0].real), float(s[0].imag)],
                                [float(s[1].real), float(s[1].imag)]],
                        "label": str(ds["label"].values[m]), "f": float(freq[m]),
                        "zeta": float(zeta[m])})
        note = ""
    else:
        note = " (no drawing for these coordinates)"
    return out, note


def _body_record(bodies, m: int, ds) -> dict:
    """One mode's animation data: every body's box (x, height, length, width, depth [m],
    kind) and its complex y, z [m], pitch, yaw [rad] (re, im), with the drawing's scale
    (:meth:`raildyn.results.bodies.BodyShapes.scale`). The page moves each box as
    ``raildyn.results.bodies.outline`` does, at the phases of one period."""
    dofs = (0, 1, 3, 4)                                   # y, z, pitch, yaw
    r = lambda v: round(float(v), 6)
    return {"bodies": [{"name": n, "kind": k, "x": r(bodies.x[j]), "h": r(bodies.height[j]),
                        "L": r(bodies.length[j]), "W": r(bodies.width[j]),
                        "D": r(bodies.depth[j]),
                        "q": [[r(bodies.shapes[j, d, m].real), r(bodies.shapes[j, d, m].imag)]
                              for d in dofs]}
                       for j, (n, k) in enumerate(zip(bodies.names, bodies.kinds))],
            "scale": float(bodies.scale(m)), "label": str(ds["label"].values[m]),
            "f": float(ds["frequency"].values[m]), "zeta": float(ds["damping_ratio"].values[m])}


def _modes_section(path: Path, ds, trains: list[Path], uid: int) -> str:
    lam = ds["eigenvalue_real"].values + 1j * ds["eigenvalue_imag"].values
    keep = np.flatnonzero(lam.imag >= 0)
    rows = [[n + 1, f"{lam[i].real:.4f}", f"{ds['frequency'].values[i]:.3f}",
             f"{ds['damping_ratio'].values[i]:.4f}", f"{ds['condition'].values[i]:.2e}",
             str(ds["label"].values[i])] for n, i in enumerate(keep)]
    table = _table(["#", "σ [1/s]", "f [Hz]", "ζ [-]", "condition", "dominant motion"], rows,
                   "modes")
    data, note = _mode_data(ds, trains)
    speed = ds.attrs.get("speed", float("nan"))
    anim = ""
    if data:
        anim = (f'<p>Least-damped oscillatory modes, animated (real motion Re(x·e^(iωt)), '
                f'exaggerated; plan view from above and side view){_esc(note)}.</p>'
                f'<div class="anim" id="anim{uid}" data-modes=\'{_esc(json.dumps(data))}\'>'
                '</div>')
    unstable = int(np.count_nonzero(lam.real > 1e-9))
    return (f"<p>{_esc(ds.attrs.get('title', ''))} at V = {speed:.2f} m/s "
            f"({speed * 3.6:.1f} km/h), {ds.attrs.get('ndof', '?')} coordinates; "
            f"{unstable} eigenvalue(s) with σ > 0. {_esc(ds.attrs.get('notes', ''))}</p>"
            + anim + f'<details><summary>mode table ({len(rows)} modes)</summary>{table}'
            '</details>')


def _stability_result(ds):
    from ..results.modal import StabilityResult
    crit = float(ds.attrs.get("critical_speed", np.nan))
    return StabilityResult(
        name=ds.attrs.get("title", "").replace("raildyn stability: ", ""),
        speeds=ds["speed"].values, eigenvalues=ds["eigenvalue_real"].values
        + 1j * ds["eigenvalue_imag"].values, labels=[str(s) for s in ds["label"].values],
        critical_speed=None if not np.isfinite(crit) else crit,
        unstable_mode=ds.attrs.get("unstable_mode") or None, unstable_index=None,
        status=ds.attrs.get("status", ""))


def _stability_section(path: Path, ds, include_js: bool = True) -> str:
    from ..plotting.interactive import root_locus_html
    r = _stability_result(ds)
    interactive = root_locus_html(r, include_js)
    return (f"<p>{_esc(ds.attrs.get('message', r.message()))}</p>"
            + (f"<div class='interactive'>{interactive}</div>" if interactive else "")
            + f"<div class='row'>{_png(r.plot('root_locus'))}{_png(r.plot('damping'))}</div>")


def _critical_section(path: Path, ds) -> str:
    """Nonlinear critical speed (``raildyn critical-speed --out``): its verdict beside the
    linear critical speed, and the figure written with it."""
    keys = (("nonlinear_critical_speed", "nonlinear critical speed", "m/s"),
            ("linear_critical_speed", "linear critical speed", "m/s"),
            ("bifurcation", "bifurcation", ""), ("reason", "reason", ""),
            ("contact", "contact", ""), ("creep_law", "creep law", ""), ("note", "note", ""))
    def shown(value):
        # a speed to a hundredth of a m/s (the refinement's round-off is not information)
        return f"{float(value):.2f}" if isinstance(value, (float, np.floating)) else value
    rows = [[label, shown(ds.attrs[k]), unit] for k, label, unit in keys
            if k in ds.attrs and str(ds.attrs[k]) not in ("", "nan")]
    img = _pngs_beside(path, f"{path.stem}.png")      # the figure written with it
    return (f"<p>{_esc(ds.attrs.get('system', ''))} — method: {_esc(ds.attrs['method'])}</p>"
            + _table(["quantity", "value", "unit"], rows) + f"<div class='row'>{img}</div>")


def _study_section(path: Path, ds) -> str:
    from ..plotting.studies import plot_study
    imgs = []
    for name, var in ds.data_vars.items():
        if name in ("status", "case_seconds") or var.dtype.kind != "f":
            continue
        if "speed" in var.dims:
            continue
        if not np.isfinite(var.values).any():
            imgs.append(f"<p>{_esc(name)}: no finite value in any case.</p>")
            continue
        imgs.append(_png(plot_study(ds, name)))
    status = ds["status"].values.ravel()
    failed = [str(s) for s in status if str(s) != "ok"]
    words = ""
    for name in ("stability_status",):
        if name in ds:
            vals, counts = np.unique(ds[name].values.astype(str), return_counts=True)
            words = "; ".join(f"{v}: {c} case(s)" for v, c in zip(vals, counts))
    dims = [d for d in ds["status"].dims]
    return (f"<p>{_esc(ds.attrs.get('study', ''))}: analysis "
            f"<b>{_esc(ds.attrs.get('analysis'))}</b>, {ds.attrs.get('design')}, "
            f"{status.size} cases, {len(failed)} failed; parameters: "
            f"{_esc(', '.join(dims))}. {_esc(words)}</p>"
            + (_table(["failed case reasons"], [[f] for f in sorted(set(failed))])
               if failed else "")
            + f"<div class='row'>{''.join(imgs)}</div>")


def _assessment_section(path: Path, ds) -> str:
    """EN 14363-style assessment (``raildyn assess --out``): every quantity per speed with its
    limit and verdict, and the value/limit figure written with it."""
    keys = [k for k in ds.data_vars if f"{k}_limit" in ds]
    rows = []
    for i, v in enumerate(ds["speed"].values):
        status = str(ds["status"].values[i])
        if status in SAFETY_STOPS:      # the stop itself is the verdict
            rows.append([f"{v:.4g}", status, "run stopped", "", "", "", "FAIL",
                         str(ds["message"].values[i])])
        for k in keys:
            val = float(ds[k].values[i])
            if not np.isfinite(val):
                continue
            ok = int(ds[f"{k}_pass"].values[i])
            rows.append([f"{v:.4g}", str(ds["status"].values[i]), k, f"{val:.4g}",
                         f"{float(ds[f'{k}_limit'].values[i]):.4g}",
                         ds[k].attrs.get("units", ""), "pass" if ok == 1 else "FAIL",
                         str(ds[f"{k}_where"].values[i])])
        if "N_MV" in ds and np.isfinite(float(ds["N_MV"].values[i])):
            rows.append([f"{v:.4g}", str(ds["status"].values[i]), "N_MV (EN 12299)",
                         f"{float(ds['N_MV'].values[i]):.3g}", "", "-",
                         str(ds["N_MV_class"].values[i]),
                         f"{ds['N_MV_where'].values[i]}; {ds['N_MV_note'].values[i]}"])
    img = _pngs_beside(path, f"{path.stem}.png")      # the figure written with it
    return (f"<p>{_esc(ds.attrs.get('train', ''))} on {_esc(ds.attrs.get('track', ''))}: "
            f"{_esc(ds.attrs.get('method', ''))}</p>"
            + _table(["speed [m/s]", "run", "quantity", "value", "limit", "unit", "verdict",
                      "where"], rows) + f"<div class='row'>{img}</div>")


def _optimisation_section(path: Path, ds) -> str:
    """Design optimisation (``raildyn optimise --out``): status, objective, each variable
    nominal → optimised within its bounds, and the figures written with it."""
    obj = ds["objective"].values
    head = (f"<p>{_esc(ds.attrs.get('title', ''))}: <b>{_esc(ds.attrs.get('status', ''))}</b>;"
            f" objective ({_esc(ds.attrs.get('objective_name', ''))}) "
            f"{float(obj[0]):.6g} → {float(obj[-1]):.6g} over {obj.size} iterations"
            + (f"; design file {_esc(ds.attrs['design_file'])}" if ds.attrs.get("design_file")
               else "") + "</p>")
    rows = []
    for k, name in enumerate(ds["variable"].values):
        unit = field_unit(str(name))[0]
        rows.append([str(name), f"{float(ds['lower'].values[k]):.4g}",
                     f"{float(ds['nominal'].values[k]):.5g}",
                     f"{float(ds['optimised'].values[k]):.5g}",
                     f"{float(ds['upper'].values[k]):.4g}", unit if unit != "-" else ""])
    return (head + _table(["variable", "lower", "nominal", "optimised", "upper", "unit"], rows)
            + f"<div class='row'>{_pngs_beside(path, f'{path.stem}_*.png')}</div>")


def _response_section(path: Path, ds) -> str:
    """Linear response (``raildyn response --out``): the r.m.s. of every output with its
    unit, and the figures written with it."""
    rms = ds["rms"].values
    units = ds["unit"].values if "unit" in ds else [""] * rms.size
    rows = [[str(o), f"{float(r):.4g}", str(u)]
            for o, r, u in zip(ds["output"].values, rms, units)]
    band = ds.attrs.get("wavelength_band_m", "none")
    head = (f"<p>{_esc(ds.attrs.get('name', ''))}: response to "
            f"{_esc(ds.attrs.get('track_psd', ''))} at {float(ds.attrs.get('speed', np.nan)):g}"
            f" m/s" + (f", wavelengths {_esc(band)} m" if band not in ("", "none") else "")
            + f"; {_esc(ds.attrs.get('description', ''))}</p>")
    return (head + _table(["output", "r.m.s.", "unit"], rows)
            + f"<div class='row'>{_pngs_beside(path, f'{path.stem}_*.png')}</div>")


def _simulation_section(path: Path, ds) -> str:
    from ..plotting.report import plot_time_histories
    rows = []
    if "y_over_q" in ds:
        yq = np.nanmax(np.abs(ds["y_over_q"].values))
        lim = float(np.nanmin(ds["nadal_limit"].values)) if "nadal_limit" in ds else np.nan
        rows.append(["max |Y/Q| (any wheel)", f"{yq:.3f}", f"{lim:.3f} (Nadal)",
                     "ok" if yq <= lim else "EXCEEDED"])
    if "sum_lateral_force" in ds:
        sy = np.nanmax(np.abs(ds["sum_lateral_force"].values), axis=0)
        lim = ds["prudhomme_limit"].values if "prudhomme_limit" in ds else np.full(sy.shape,
                                                                                  np.nan)
        k = int(np.nanargmax(sy / lim))
        rows.append(["max |ΣY| (worst running gear, kN)", f"{sy[k] / 1e3:.2f}",
                     f"{lim[k] / 1e3:.2f} (Prud'homme 10 kN + P/3)",
                     "ok" if sy[k] <= lim[k] else "EXCEEDED"])
    if "delta_q_over_q" in ds:
        dq = np.nanmax(ds["delta_q_over_q"].values)
        rows.append(["max ΔQ/Q", f"{dq:.3f}", f"{DELTA_Q_LIMIT} (EN 14363 twist, reference)",
                     "ok" if dq <= DELTA_Q_LIMIT else "EXCEEDED"])
    for name in ("car_lateral_acceleration", "perceived_lateral_acceleration"):
        if name in ds:
            rows.append([f"max |{name}| [m/s²]", f"{np.nanmax(np.abs(ds[name].values)):.3f}",
                         "", ""])
    attrs = ", ".join(f"{k} = {v}" for k, v in ds.attrs.items()
                      if k in ("train", "track", "speed", "creep_law", "contact"))
    if "wheel_creep_law" in ds:            # [nonlinear.creep_laws]: the wheels of other laws
        laws = ds["wheel_creep_law"].values
        names = ds["running_gear_body"].values        # a topology run's, as wheel_creep_law
        own = [f"{names[i]} {side}: {laws[i, w]}" for i in range(laws.shape[0])
               for w, side in enumerate(("left", "right"))
               if laws[i, w] != ds.attrs.get("creep_law")]
        attrs += f" (other wheels: {'; '.join(own)})"
    return (f"<p>{_esc(path.name)}: {_esc(attrs)}</p>"
            + (_table(["safety indicator", "value", "limit", "verdict"], rows, "safety")
               if rows else "") + _png(plot_time_histories(ds)))


_CSS = """
body{font-family:sans-serif;margin:1.5em;max-width:1250px;color:#222}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;font-size:12px;margin:.5em 0}
td,th{border:1px solid #ddd;padding:2px 6px;text-align:left}th{background:#f0f0f0}
img.plot{max-width:600px;margin:4px;border:1px solid #eee}.row{display:flex;flex-wrap:wrap}
.anim{display:flex;flex-wrap:wrap}.mode{margin:4px;border:1px solid #ddd;padding:4px}
.mode p{margin:2px;font-size:12px}svg.view{background:#fafafa}
"""

_JS = """
(function(){
 var KIND=['#1f77b4','#d62728','#2ca02c','#ff7f0e','#9467bd','#8c564b'];
 // every body a box: plan (x, y) corners at p_z = 0, side (x, z) corners at p_y = 0, moved
 // by the small-rotation law d_y = y + psi p_x, d_x = -psi p_y (plan); d_z = z - chi p_x,
 // d_x = chi p_z (side), the motion Re(q e^(i ph)) times the stated scale
 function bodyViews(m, it, view, box){
   var ns='http://www.w3.org/2000/svg', b=m.bodies, kinds=[];
   var x0=1e9, x1=-1e9, w=0, z0=1e9, z1=-1e9;
   b.forEach(function(o){ x0=Math.min(x0,o.x-o.L/2); x1=Math.max(x1,o.x+o.L/2);
     w=Math.max(w,o.W); z0=Math.min(z0,o.h-o.D/2); z1=Math.max(z1,o.h+o.D/2);
     if(kinds.indexOf(o.kind)<0) kinds.push(o.kind); });
   // plan: y in [-w, w] (half the widest body's width of motion, the stated scale's limit);
   // side: z from the lowest to the highest box, with the same margin
   var pad=0.5*w, sx=(W-20)/((x1-x0)||1), sz=(H-20)/((z1-z0)+2*pad);
   it.map={plan:{sx:sx, ox:10-sx*x0, sy:(H-20)/(w+2*pad), oy:H/2},
           side:{sx:sx, ox:10-sx*x0, sy:sz, oy:H-10+sz*(z0-pad)}};
   var scale=document.createElement('p');
   scale.textContent='motion \u00d7 '+m.scale.toPrecision(3)+' ';
   kinds.forEach(function(k,i){ var sp=document.createElement('span');
     sp.textContent='\u25a0 '+k+' '; sp.style.color=KIND[i%KIND.length]; scale.appendChild(sp); });
   box.appendChild(scale);
   it.polys={plan:[], side:[]};
   [['plan','plan view (from above), front to the right'],['side','side view']].forEach(function(v){
     var svg=view(v[1]);
     if(v[0]=='side'){ var rail=svg.querySelector('line'); var yr=it.map.side.oy.toFixed(1);
       rail.setAttribute('y1',yr); rail.setAttribute('y2',yr); }      // the rail plane z = 0
     var order=b.map(function(o,j){return j;});       // larger boxes behind smaller ones
     var area=function(o){return o.L*(v[0]=='plan'?o.W:o.D);};
     order.sort(function(p,q){return area(b[q])-area(b[p]);});
     order.forEach(function(j){ var o=b[j], pg=document.createElementNS(ns,'polygon');
       var c=KIND[kinds.indexOf(o.kind)%KIND.length];
       pg.setAttribute('fill',c); pg.setAttribute('fill-opacity','0.5'); pg.setAttribute('stroke',c);
       pg.setAttribute('class','body'); pg.setAttribute('data-body',o.name);
       svg.appendChild(pg); it.polys[v[0]][j]=pg; });
   });
 }
 // corners [[X, Y]...] [m] of body o in view v for the motion q = (y, z, pitch, yaw), already
 // scaled (as raildyn.results.bodies.outline)
 function corners(o, q, v){
   var px=[-o.L/2,o.L/2,o.L/2,-o.L/2], half=(v=='plan'?o.W:o.D)/2, pq=[-half,-half,half,half];
   var out=[];
   for(var n=0;n<4;n++){
     if(v=='plan') out.push([o.x+px[n]-q[3]*pq[n], pq[n]+q[0]+q[3]*px[n]]);
     else out.push([o.x+px[n]+q[2]*pq[n], o.h+pq[n]+q[1]-q[2]*px[n]]); }
   return out;
 }
 window.raildynCorners=corners;
 function moveBodies(it, ph){
   var c=Math.cos(ph), s=Math.sin(ph), k=it.m.scale;
   it.m.bodies.forEach(function(o,j){
     var q=o.q.map(function(a){return k*(a[0]*c-a[1]*s);});   // Re(q e^(i ph)) x scale
     ['plan','side'].forEach(function(v){ var t=it.map[v];
       it.polys[v][j].setAttribute('points', corners(o, q, v).map(function(p){
         return (t.ox+t.sx*p[0]).toFixed(1)+','+(t.oy-t.sy*p[1]).toFixed(1); }).join(' '));
     });
   });
 }
 function pts(xs, re, im, ph, sx, x0, y0, sy){
   var c=Math.cos(ph), s=Math.sin(ph), out=[];
   for(var i=0;i<xs.length;i++){ out.push((x0+sx*xs[i]).toFixed(1)+','+
     (y0-sy*(re[i]*c-im[i]*s)).toFixed(1)); }
   return out.join(' ');
 }
 function peak(a){var m=0;for(var i=0;i<a[0].length;i++){m=Math.max(m,Math.hypot(a[0][i],a[1][i]));}return m||1;}
 var W=520,H=90,items=[];
 document.querySelectorAll('.anim').forEach(function(div){
   JSON.parse(div.getAttribute('data-modes')).forEach(function(m){
     var box=document.createElement('div'); box.className='mode';
     var ns='http://www.w3.org/2000/svg';
     var p=document.createElement('p');
     p.textContent=m.label+'  f = '+m.f.toFixed(3)+' Hz, zeta = '+m.zeta.toFixed(4);
     box.appendChild(p);
     function view(title){ var svg=document.createElementNS(ns,'svg');
       svg.setAttribute('width',W); svg.setAttribute('height',H); svg.setAttribute('class','view');
       var t=document.createElementNS(ns,'text'); t.setAttribute('x',4); t.setAttribute('y',12);
       t.setAttribute('font-size','10'); t.textContent=title; svg.appendChild(t);
       var base=document.createElementNS(ns,'line'); base.setAttribute('x1',10);
       base.setAttribute('x2',W-10); base.setAttribute('y1',H/2); base.setAttribute('y2',H/2);
       base.setAttribute('stroke','#ccc'); svg.appendChild(base); box.appendChild(svg); return svg;}
     function poly(svg,color,width){var l=document.createElementNS(ns,'polyline');
       l.setAttribute('fill','none'); l.setAttribute('stroke',color); l.setAttribute('stroke-width',width);
       svg.appendChild(l); return l;}
     var it={m:m};
     if(m.bodies){ bodyViews(m, it, view, box); }
     else if(m.rig){ var svg=view('plan view: wheelset (lateral u, yaw psi)');
       it.axle=poly(svg,'#c33',4); }
     else { var xs=m.x, span=(xs[xs.length-1]-xs[0])||1, sx=(W-30)/span;
       var sc=peak([m.y[0].concat(m.u?m.u[0]:[], m.z?m.z[0]:[]),
                    m.y[1].concat(m.u?m.u[1]:[], m.z?m.z[1]:[])]);   // one scale, both views
       it.sx=sx; it.sc=0.38*H/sc; it.x0=15-sx*xs[0];
       var plan=view('plan view (from above), front to the right');
       it.cars=poly(plan,'#1f77b4',3);
       if(m.u){ it.gears=poly(plan,'#d62728',1.5); it.gears.setAttribute('stroke-dasharray','3,3'); }
       if(m.z){ var side=view('side view'); it.side=poly(side,'#2ca02c',3);
         it.zsc=it.sc; }
     }
     div.appendChild(box); items.push(it);
   });
 });
 window.raildynAnimations=items.length;
 window.raildynFrames=0;
 function frame(ts){
   var ph=2*Math.PI*((ts||0)/2000%1);
   window.raildynFrames++;
   items.forEach(function(it){ var m=it.m;
     if(m.bodies){ moveBodies(it, ph); return; }
     if(m.rig){ var c=Math.cos(ph),s=Math.sin(ph);
       var u=(m.rig[0][0]*c-m.rig[0][1]*s), ps=(m.rig[1][0]*c-m.rig[1][1]*s);
       var nu=peak([[m.rig[0][0]],[m.rig[0][1]]]), np_=peak([[m.rig[1][0]],[m.rig[1][1]]]);
       var yy=H/2-0.35*H*u/nu, a=0.5*ps/np_;
       it.axle.setAttribute('points',(W/2-30*Math.sin(a)).toFixed(1)+','+(yy-30*Math.cos(a)).toFixed(1)+' '+
         (W/2+30*Math.sin(a)).toFixed(1)+','+(yy+30*Math.cos(a)).toFixed(1)); return; }
     it.cars.setAttribute('points',pts(m.x,m.y[0],m.y[1],ph,it.sx,it.x0,H/2,it.sc));
     if(it.gears) it.gears.setAttribute('points',pts(m.x,m.u[0],m.u[1],ph,it.sx,it.x0,H/2,it.sc));
     if(it.side) it.side.setAttribute('points',pts(m.x,m.z[0],m.z[1],ph,it.sx,it.x0,H/2,it.zsc));
   });
   window.requestAnimationFrame(frame);
 }
 frame(0);
})();
"""


def build_report(folders: Iterable[str | Path], train: str | Path | None = None,
                 title: str = "raildyn report", on_skip=None) -> str:
    """The HTML text of the report of the results in ``folders``.

    ``on_skip(folder, message)``, when given, is called for each folder in which nothing the
    report shows was found (the report goes on without it; none at all is an error).
    """
    from .. import __version__
    inp = collect(list(folders), train)
    for f in inp.skipped:
        if on_skip is not None:
            on_skip(f, f"{f}: skipped, nothing the report shows in it (it looks for "
                       f"{LOOKS_FOR})")
    parts = [f"<h1>{_esc(title)}</h1><p>raildyn {__version__}. Results from: "
             + ", ".join(_esc(str(f)) for f in folders) + ".</p>"]
    trains, seen = [], set()
    for t in inp.trains:                       # the same file found twice: once
        key = Path(t).read_bytes()
        if key not in seen:
            seen.add(key)
            trains.append(t)
    if trains:
        parts.append("<h2>Train description</h2>" + "".join(
            f"<details open><summary>{_esc(Path(t).name)}</summary>{_train_section(t)}"
            "</details>" for t in trains[:3]))
    for k, (p, ds) in enumerate(inp.modes):
        parts.append(f"<h2 id='modes{k}'>Modes — {_esc(p)}</h2>"
                     + _modes_section(p, ds, inp.trains, k))
    for p, ds in inp.critical:
        parts.append(f"<h2>Nonlinear critical speed — {_esc(p)}</h2>"
                     + _critical_section(p, ds))
    for k, (p, ds) in enumerate(inp.stability):
        parts.append(f"<h2>Stability versus speed — {_esc(p)}</h2>"
                     + _stability_section(p, ds, include_js=k == 0))
    for p, ds in inp.assessments:
        parts.append(f"<h2>Assessment (EN 14363 style) — {_esc(p)}</h2>"
                     + _assessment_section(p, ds))
    for p, ds in inp.optimisations:
        parts.append(f"<h2>Design optimisation — {_esc(p)}</h2>" + _optimisation_section(p, ds))
    for p, ds in inp.responses:
        parts.append(f"<h2>Linear response to track irregularities — {_esc(p)}</h2>"
                     + _response_section(p, ds))
    for p, ds in inp.simulations:
        parts.append(f"<h2>Simulation — {_esc(p)}</h2>" + _simulation_section(p, ds))
    for p, ds in inp.studies:
        parts.append(f"<h2>Parametric study — {_esc(p)}</h2>" + _study_section(p, ds))
    body = "\n".join(parts)
    return (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{_esc(title)}</title><style>{_CSS}</style></head><body>{body}"
            f"<script>{_JS}</script></body></html>")


def write_report(folders: Iterable[str | Path], output: str | Path,
                 train: str | Path | None = None, title: str = "raildyn report",
                 on_skip=None) -> Path:
    """Write the report to ``output`` (one self-contained HTML file) and return its path;
    ``on_skip`` as in :func:`build_report`."""
    out = Path(output)
    if out.is_dir():
        raise InputError("-o", f"got {str(output)!r}; a folder, expected an .html file path")
    text = build_report(folders, train, title, on_skip)
    blocked = next((p for p in out.parents if p.exists() and not p.is_dir()), None)
    if blocked is not None:
        raise InputError("-o", f"cannot write {str(output)!r}: {blocked} is a file, not a folder")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError("-o", f"cannot write {str(output)!r}: {exc.strerror or exc}") from None
    return out
