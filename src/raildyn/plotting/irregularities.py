"""Figures of track irregularities: channels versus distance, Welch PSD against the target."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_channels", "plot_psd", "save_irregularity_figures"]

_LABELS = {"alignment": "alignment a [mm]", "level": "level v [mm]",
           "cross_level": "cross level c [mm]", "gauge": "gauge g [mm]"}


def _figure(fig, size):
    from matplotlib.figure import Figure

    if fig is None:
        return Figure(figsize=size, layout="constrained")
    fig.clear()
    return fig


def plot_channels(irr, fig=None, path: str | Path | None = None):
    """The four channels [mm] versus distance s [m], one panel each, with their r.m.s.

    Parameters
    ----------
    irr : raildyn.track.irregularities.Irregularities
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (cleared); a new ``Figure`` (no pyplot state) by default.
    path : str or Path, optional
        When given, the figure is saved there as PNG.
    """
    from ..track.spectra import CHANNELS

    fig = _figure(fig, (9.0, 8.0))
    axes = fig.subplots(4, 1, sharex=True)
    rms = irr.rms()
    for ax, ch in zip(axes, CHANNELS):
        ax.plot(irr.distance, 1e3 * getattr(irr, ch), lw=0.6, color="k")
        ax.set_ylabel(_LABELS[ch])
        ax.text(0.99, 0.95, f"r.m.s. {rms[ch] * 1e3:.2f} mm", transform=ax.transAxes,
                ha="right", va="top", fontsize="small")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("distance s [m]")
    axes[0].set_title(f"Track irregularities{': ' + irr.source if irr.source else ''}",
                      fontsize="medium")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def plot_psd(irr, spectrum=None, band=None, fig=None, path: str | Path | None = None,
             segment_length: float | None = None):
    """Welch PSD of each channel (one-sided in Ω, m²/(rad/m)) against the target, log-log.

    Parameters
    ----------
    irr : raildyn.track.irregularities.Irregularities
    spectrum : str or TrackSpectrum, optional
        Target spectrum drawn over ``band``.
    band : (float, float), optional
        Wavelength band (λmin, λmax) [m] of the target (default 3–150 m), marked on the axes.
    segment_length : float, optional
        Welch segment length [m] (see :func:`raildyn.track.irregularities.welch_psd`).
    """
    from ..track.spectra import CHANNELS, DEFAULT_BAND, check_band, resolve_spectrum

    omega, psd = irr.psd(segment_length)
    keep = omega > 0
    lo, hi = check_band(DEFAULT_BAND if band is None else band)
    fig = _figure(fig, (9.0, 7.0))
    axes = fig.subplots(2, 2).ravel()
    target = None if spectrum is None else resolve_spectrum(spectrum)
    for ax, ch in zip(axes, CHANNELS):
        ax.loglog(omega[keep], psd[ch][keep], lw=0.8, color="tab:blue", label="Welch estimate")
        if target is not None:
            w = np.geomspace(2 * np.pi / hi, 2 * np.pi / lo, 300)
            ax.loglog(w, target(ch, w), lw=1.5, color="k", ls="--", label=f"{target.name}")
        for edge in (2 * np.pi / hi, 2 * np.pi / lo):
            ax.axvline(edge, color="0.6", lw=0.8, ls=":")
        ax.set_title(ch.replace("_", " "), fontsize="medium")
        ax.set_xlabel("Ω [rad/m]")
        ax.set_ylabel("S(Ω) [m²/(rad/m)]")
        ax.grid(alpha=0.3, which="both")
        finite = psd[ch][keep][psd[ch][keep] > 0]
        if finite.size:
            ax.set_ylim(max(finite.min(), finite.max() * 1e-8), finite.max() * 5)
    axes[0].legend(fontsize="small", loc="lower left")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def save_irregularity_figures(irr, out: str | Path, spectrum=None, band=None) -> list[Path]:
    """Write ``irregularities.png`` (channels) and ``irregularities_psd.png`` into ``out``."""
    out = Path(out)
    paths = [out / "irregularities.png", out / "irregularities_psd.png"]
    plot_channels(irr, path=paths[0])
    plot_psd(irr, spectrum=spectrum, band=band, path=paths[1])
    return paths
