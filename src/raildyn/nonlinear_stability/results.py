"""Results of the nonlinear critical-speed methods: data, text summary, JSON, NetCDF, plots."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .classification import classify_bifurcation

__all__ = ["BifurcationResult", "RampResult"]


def _num(x):
    return None if x is None or (isinstance(x, float) and not math.isfinite(x)) else float(x)


def _ref_lines(ref) -> list[str]:
    lines = []
    lm = ref.get("linear_model")
    lines.append("linear critical speed (linear model, Joly/Kalker [contact]): "
                 + (f"{lm:.2f} m/s" if lm is not None else f"none ({ref.get('linear_model_status')})"))
    if ref.get("own_linearisation") is not None:
        lines.append(f"linear critical speed (this nonlinear model linearised at rest): "
                     f"{ref['own_linearisation']:.2f} m/s")
    if ref.get("note"):
        lines.append(f"note: {ref['note']}")
    return lines


_JSON_UNITS = {
    **{k: "m/s" for k in ("speeds", "nonlinear_critical_speed", "lower_bound",
                          "small_oscillation_speed", "linear_critical_speed",
                          "linear_critical_speed_linear_model",
                          "linear_critical_speed_own_linearisation", "v_start", "v_end",
                          "v_end_planned")},
    **{k: "m" for k in ("initial_amplitudes", "amplitude_small", "amplitude_large",
                        "threshold_m", "disturbance")},
    "deceleration": "m/s^2", "t_end": "s", "wall_s": "s"}
"""Units of the numbers in both methods' JSON (given there as ``units``)."""


def _with_units(d: dict) -> dict:
    """``d`` with ``units``: the unit of each of its keys that has one."""
    return {**d, "units": {k: u for k, u in _JSON_UNITS.items() if k in d}}


def creep_law_name(desc, case) -> str:
    """The creep law the runs used: the one asked for, else the description's ``[nonlinear]``
    one (with the wheels ``[nonlinear.creep_laws]`` names), else the rig's default (a rig
    file has no ``[nonlinear]`` table)."""
    if case.creep_law:
        return str(case.creep_law)
    nl = getattr(desc, "nonlinear", None)
    if nl is not None and getattr(nl, "creep_law", None):
        own = "; ".join(f"{key}: {law}" for key, law in getattr(nl, "creep_laws", ()))
        return str(nl.creep_law) + (f" ({own})" if own else "")
    from ..simulation.rig import RigSystem
    return RigSystem.__dataclass_fields__["creep_law"].default


def _model_attrs(desc, case) -> dict:
    return {"system": getattr(desc, "name", ""), "source": getattr(desc, "source", "") or "",
            "kind": "rig" if type(desc).__name__ == "Rig" else "train",
            "contact": case.contact, "creep_law": creep_law_name(desc, case)}


class _Saved:
    """What both results share: NetCDF and JSON output of their dataset / summary."""

    def _attrs(self) -> dict:
        """Scalar entries of the JSON summary, as NetCDF attributes (None → "", a bool → 0
        or 1: NetCDF has no boolean attribute)."""
        return {k: ("" if v is None else int(v) if isinstance(v, bool) else v)
                for k, v in self.to_json_dict().items()
                if isinstance(v, (str, float, int)) or v is None}

    def to_netcdf(self, path) -> Path:
        path = Path(path)
        self.to_dataset().to_netcdf(path)
        return path

    def to_json(self) -> str:
        return json.dumps(self.to_json_dict())


@dataclass(eq=False)
class BifurcationResult(_Saved):
    """Limit-cycle amplitude versus speed from a small and a large disturbance.

    Attributes
    ----------
    speeds : ndarray (n,) [m/s]
    initial_amplitudes : (float, float) [m]
    amplitude : ndarray (n, 2) [m]
        max |u| over the last window, column 0 from the small, 1 from the large disturbance.
    growth_rate : ndarray (n, 2) [1/s]
        Envelope growth rate over the last two windows (inf: the run stopped, e.g. flange
        climbing).
    sustained : bool ndarray (n, 2)
    status : ndarray (n, 2) of str
    nonlinear_critical_speed : float or None [m/s]
    lower_bound : float or None [m/s]
        Highest speed of the grid below it where the large disturbance does not keep that
        limit cycle.
    kind : str
        "subcritical", "supercritical", "no limit cycle in the range" or "divergent" (the
        runs at the onset stop instead of settling: no bounded limit cycle).
    reason : str
    linear : dict
        Linear critical speeds (:func:`raildyn.nonlinear_stability.methods.linear_reference`).
    small_oscillation_speed : float or None [m/s]
        Lowest speed of a sustained oscillation below the limit cycle and distinct from it
        (:func:`raildyn.nonlinear_stability.classification.classify_bifurcation`), None if none.
    """

    description: object
    case: object
    speeds: np.ndarray
    initial_amplitudes: tuple
    amplitude: np.ndarray
    growth_rate: np.ndarray
    sustained: np.ndarray
    status: np.ndarray
    nonlinear_critical_speed: float | None
    lower_bound: float | None
    kind: str
    reason: str
    linear: dict
    threshold: float
    decay_rate: float
    wall_s: float
    small_oscillation_speed: float | None = None

    @classmethod
    def from_rows(cls, desc, case, speeds, amps, rows, ref, threshold, decay_rate):
        amp = np.array([[r["amplitude"] for r in row] for row in rows])
        rate = np.array([[r["growth_rate"] for r in row] for row in rows])
        status = np.array([[r["status"] for r in row] for row in rows], dtype=object)
        sus = (amp > threshold) & (rate > -decay_rate)
        vl = ref.get("own_linearisation") or ref.get("linear_model")
        stopped = status != "completed"
        c = classify_bifurcation(speeds, amp[:, 0], amp[:, 1], sus[:, 0], sus[:, 1], vl,
                                 growth_small=rate[:, 0], decay_rate=decay_rate,
                                 stopped_small=stopped[:, 0], stopped_large=stopped[:, 1])
        wall = float(sum(r["wall_s"] for row in rows for r in row))
        return cls(desc, case, np.asarray(speeds, float), tuple(amps), amp, rate, sus, status,
                   c["nonlinear_critical_speed"], c["lower_bound"], c["kind"], c["reason"],
                   ref, float(threshold), float(decay_rate), wall,
                   c["small_oscillation_speed"])

    @property
    def linear_critical_speed(self) -> float | None:
        """The reference linear critical speed [m/s]: the model's own linearisation when it
        is meaningful, else the linear model's."""
        return self.linear.get("own_linearisation") or self.linear.get("linear_model")

    def summary(self) -> str:
        lines = [f"bifurcation diagram: {self.description.name} ({self.case.contact} contact, "
                 f"creep law {creep_law_name(self.description, self.case)}), "
                 f"{self.case.t_end:g} s per run",
                 f"{'V [m/s]':>10} {'A small [mm]':>12} {'A large [mm]':>12}  sustained  "
                 "status"]
        for i, v in enumerate(self.speeds):
            s = "/".join("yes" if x else "no" for x in self.sustained[i])
            st = "/".join(str(x) for x in self.status[i])
            lines.append(f"{v:10.2f} {self.amplitude[i, 0] * 1e3:12.3f} "
                         f"{self.amplitude[i, 1] * 1e3:12.3f}  {s:>9}  {st}")
        vn = self.nonlinear_critical_speed
        lines.append("nonlinear critical speed: " + (
            f"{vn:.2f} m/s" + (self._below() if self.lower_bound is not None
                               else " (lowest speed run)")
            if vn is not None else "none in the range"))
        if self.small_oscillation_speed is not None:
            lines.append(f"small oscillation distinct from the limit cycle from "
                         f"{self.small_oscillation_speed:.2f} m/s")
        lines += _ref_lines(self.linear)
        vl = self.linear_critical_speed
        if vn is not None and vl is not None:
            lines.append(f"ratio nonlinear / linear: {vn / vl:.3f}")
        lines.append(f"bifurcation: {self.kind} — {self.reason}")
        return "\n".join(lines)

    def _below(self) -> str:
        lb, so = self.lower_bound, self.small_oscillation_speed
        if so is not None and lb >= so:
            return f" (at {lb:.2f} m/s only the small oscillation)"
        return f" (stable at {lb:.2f} m/s)"

    def table(self) -> str:
        return self.summary()

    def to_json_dict(self) -> dict:
        return _with_units({"method": "bifurcation", **_model_attrs(self.description, self.case),
                "speeds": [float(v) for v in self.speeds],
                "initial_amplitudes": [float(a) for a in self.initial_amplitudes],
                "amplitude_small": [_num(float(a)) for a in self.amplitude[:, 0]],
                "amplitude_large": [_num(float(a)) for a in self.amplitude[:, 1]],
                "sustained_small": [bool(s) for s in self.sustained[:, 0]],
                "sustained_large": [bool(s) for s in self.sustained[:, 1]],
                "status_small": [str(s) for s in self.status[:, 0]],
                "status_large": [str(s) for s in self.status[:, 1]],
                "nonlinear_critical_speed": _num(self.nonlinear_critical_speed),
                "lower_bound": _num(self.lower_bound),
                "small_oscillation_speed": _num(self.small_oscillation_speed),
                "linear_critical_speed": _num(self.linear_critical_speed),
                "linear_critical_speed_linear_model": _num(self.linear.get("linear_model")),
                "linear_critical_speed_own_linearisation": _num(
                    self.linear.get("own_linearisation")),
                "bifurcation": self.kind, "reason": self.reason,
                "note": self.linear.get("note", ""), "t_end": self.case.t_end,
                "threshold_m": self.threshold, "wall_s": self.wall_s})

    def to_dataset(self):
        import xarray as xr
        d = ("speed", "disturbance")
        ds = xr.Dataset(
            {"limit_cycle_amplitude": (d, self.amplitude, {
                "units": "m", "long_name": "max |u| over the last window"}),
             "envelope_growth_rate": (d, np.where(np.isfinite(self.growth_rate),
                                                  self.growth_rate, np.nan),
                                      {"units": "1/s"}),
             "sustained": (d, self.sustained.astype(np.int8), {"units": "1"}),
             "status": (d, self.status.astype(str))},
            coords={"speed": ("speed", self.speeds, {"units": "m/s"}),
                    "disturbance": ("disturbance", ["small", "large"]),
                    "initial_amplitude": ("disturbance", np.array(self.initial_amplitudes),
                                          {"units": "m"})})
        ds.attrs.update(self._attrs())
        return ds

    def plot(self, ax=None):
        """Bifurcation diagram: amplitude versus speed, both branches, critical speeds."""
        from ..plotting.bifurcation import plot_bifurcation
        return plot_bifurcation(self, ax=ax)


@dataclass(eq=False)
class RampResult(_Saved):
    """A decelerating run: |u| and its envelope versus speed, the speed where it dies out.

    Attributes
    ----------
    t : ndarray [s]; u : ndarray [m] (the largest |u| of the running gears for a train);
    speed : ndarray [m/s]; envelope : ndarray [m] (trailing max |u|)
    threshold : float [m]
    nonlinear_critical_speed : float or None [m/s]
        Speed at which the envelope last exceeded the threshold (None: still oscillating at
        the end speed, or no oscillation at the start).
    """

    description: object
    case: object
    t: np.ndarray
    u: np.ndarray
    speed: np.ndarray
    envelope: np.ndarray
    threshold: float
    nonlinear_critical_speed: float | None
    status: str
    message: str
    linear: dict
    deceleration: float
    disturbance: float
    method_note: str
    v_end_planned: float | None = None

    @property
    def stopped_early(self) -> bool:
        """The run stopped (a stop event, a solver failure) before the ramp's end."""
        return self.status != "completed"

    @property
    def linear_critical_speed(self):
        return self.linear.get("own_linearisation") or self.linear.get("linear_model")

    def summary(self) -> str:
        vn = self.nonlinear_critical_speed
        v_end = self.speed[-1] if self.v_end_planned is None else self.v_end_planned
        if vn is not None:
            dies = f"{vn:.2f} m/s"
        elif self.stopped_early:
            dies = (f"not determined: the run stopped at {self.speed[-1]:.1f} m/s, before the "
                    f"ramp's end at {v_end:.1f} m/s")
        else:
            dies = "not within the ramp"
        lines = [f"deceleration ramp: {self.description.name} ({self.case.contact} contact), "
                 f"{self.speed[0]:.1f} → {v_end:.1f} m/s at {self.deceleration:g} m/s², "
                 f"disturbance {self.disturbance * 1e3:g} mm; {self.method_note}",
                 f"run: {self.status} ({self.message})"
                 + (f" at t = {self.t[-1]:.2f} s, V = {self.speed[-1]:.1f} m/s"
                    if self.stopped_early else ""),
                 f"limit cycle dies out at: {dies} "
                 f"(envelope threshold {self.threshold * 1e3:.3f} mm)"]
        lines += _ref_lines(self.linear)
        vl = self.linear_critical_speed
        if vn is not None and vl is not None:
            lines.append(f"ratio nonlinear / linear: {vn / vl:.3f}"
                         + (" — below the linear critical speed (a ramp alone cannot tell a "
                               "subcritical fold from a different small-amplitude linearisation;"
                               " see the bifurcation diagram)" if vn < vl * 0.99 else ""))
        return "\n".join(lines)

    def table(self) -> str:
        return self.summary()

    def to_json_dict(self) -> dict:
        return _with_units({"method": "ramp", **_model_attrs(self.description, self.case),
                "nonlinear_critical_speed": _num(self.nonlinear_critical_speed),
                "linear_critical_speed": _num(self.linear_critical_speed),
                "linear_critical_speed_linear_model": _num(self.linear.get("linear_model")),
                "linear_critical_speed_own_linearisation": _num(
                    self.linear.get("own_linearisation")),
                "v_start": float(self.speed[0]), "v_end": float(self.speed[-1]),
                "v_end_planned": _num(self.v_end_planned),
                "stopped_early": self.stopped_early,
                "deceleration": self.deceleration, "disturbance": self.disturbance,
                "threshold_m": self.threshold, "status": self.status,
                "message": self.message, "method_note": self.method_note,
                "note": self.linear.get("note", "")})

    def to_dataset(self):
        import xarray as xr
        ds = xr.Dataset(
            {"lateral_displacement": ("time", self.u, {"units": "m", "long_name": "|u| max "
                                                       "over running gears (train) or u (rig)"}),
             "envelope": ("time", self.envelope, {"units": "m"}),
             "speed": ("time", self.speed, {"units": "m/s"})},
            coords={"time": ("time", self.t, {"units": "s"})})
        ds.attrs.update(self._attrs())
        return ds

    def plot(self, ax=None):
        """Amplitude versus speed along the ramp, with the critical speeds."""
        from ..plotting.bifurcation import plot_ramp
        return plot_ramp(self, ax=ax)
