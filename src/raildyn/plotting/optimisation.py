"""Figures of a design optimisation: convergence history, root locus before and after, and the
design variables' normalised change."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .titles import fitted

__all__ = ["plot_optimisation", "save_optimisation_figures"]


def plot_optimisation(result, kind: str = "history") -> Figure:
    from ..errors import InputError
    try:
        fn = {"history": _history, "locus": _locus, "variables": _variables}[kind]
    except KeyError:
        raise InputError("kind", f"got {kind!r}; expected 'history', 'locus' or "
                         "'variables'") from None
    return fn(result)


def _history(result) -> Figure:
    """Objective, constraint margins (a panel only when the problem has constraints) and the
    gradient's norm per iteration."""
    ds = result.to_dataset()
    constrained = bool(ds.constraint.size)
    fig = Figure(figsize=(7.5, 6.0 if constrained else 4.4))
    axes = fig.subplots(3 if constrained else 2, 1, sharex=True)
    it = ds.iteration.values
    axes[0].plot(it, ds.objective.values, "o-", ms=3)
    axes[0].set_ylabel(f"objective\n({result.objective_name})", fontsize=8)
    if constrained:
        for name in ds.constraint.values:
            axes[1].plot(it, ds.constraint_margin.sel(constraint=name).values, "o-", ms=3,
                         label=str(name))
        axes[1].axhline(0.0, color="k", lw=0.8)
        axes[1].set_ylabel("tightest margin\n(≥ 0 satisfied)", fontsize=8)
        axes[1].legend(fontsize=7)
    axes[-1].semilogy(it, np.maximum(ds.gradient_norm.values, 1e-16), "o-", ms=3)
    axes[-1].set_ylabel("|df/du|", fontsize=8)
    axes[-1].set_xlabel("iteration")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(fitted(fig, f"{result.name}: {result.status}", 8), fontsize=8)
    fig.tight_layout()
    return fig


def _locus(result) -> Figure:
    """Oscillatory eigenvalues up to 5 Hz over the speed range, nominal (grey) and optimised
    (colour by speed), with the line of the damping-ratio limit when there is one."""
    fig = Figure(figsize=(7.5, 5.5))
    ax = fig.add_subplot()
    sc = None
    for lam, style in ((result.locus_before, "before"), (result.locus_after, "after")):
        f = lam.imag / (2 * np.pi)
        keep = (f > 1e-3) & (f <= 5.0)
        v = np.broadcast_to(result.locus_speeds[:, None], lam.shape)[keep]
        if style == "before":
            ax.scatter(lam.real[keep], f[keep], s=3, color="0.7", label="nominal")
        else:
            sc = ax.scatter(lam.real[keep], f[keep], s=4, c=v, cmap="viridis",
                            label="optimised")
    if result.damping_limit is not None:
        z = result.damping_limit
        fmax = ax.get_ylim()[1]
        w = 2 * np.pi * np.array([0.0, fmax])
        ax.plot(-z * w / np.sqrt(1 - z ** 2), w / (2 * np.pi), "r--", lw=1,
                label=f"ζ = {z:g}")
    ax.axvline(0.0, color="k", lw=0.8)
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="speed V [m/s]")
    lo = min(np.percentile(result.locus_before.real, 50), np.percentile(
        result.locus_after.real, 50))
    hi = max(result.locus_before.real.max(), result.locus_after.real.max(), 0.0)
    ax.set_xlim(max(lo, -30.0) - 0.5, hi + 0.5)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("σ = Re(s) [1/s]")
    ax.set_ylabel("f = Im(s)/2π [Hz]")
    ax.set_title(fitted(ax, f"{result.name}: root locus before and after "
                        f"({result.locus_speeds[0]:g}–{result.locus_speeds[-1]:g} m/s)", 8),
                 fontsize=8)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _variables(result) -> Figure:
    fig = Figure(figsize=(7.5, 0.9 + 0.55 * len(result.paths)))
    ax = fig.add_subplot()
    y = np.arange(len(result.paths))
    ch = result.normalised_change
    ax.barh(y, ch, color=["C3" if c > 0 else "C0" for c in ch])
    for yi, c, p0, p in zip(y, ch, result.nominal, result.values):
        ax.text(c, yi, f"  {p0:.3g} → {p:.3g}", va="center", fontsize=7,
                ha="left" if c >= 0 else "right")
    ax.set_yticks(y, [p for p in result.paths], fontsize=7)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlim(-1.1, 1.1)
    ax.set_xlabel("change / range of the variable (log range for log-scale variables)")
    ax.set_title(f"{result.name}: design variables, nominal → optimised", fontsize=8)
    ax.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    return fig


def save_optimisation_figures(result, out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for kind, name in (("history", "optimise_history.png"), ("locus", "optimise_locus.png"),
                       ("variables", "optimise_variables.png")):
        p = out / name
        result.plot(kind).savefig(p, dpi=110)
        paths.append(p)
    return paths
