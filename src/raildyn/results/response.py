"""Result of a frequency-domain response to track irregularities (``raildyn response``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["ResponseResult"]


@dataclass(frozen=True, eq=False)
class ResponseResult:
    """FRFs, response PSDs and r.m.s. of every output at one speed.

    ``dataset`` (xarray) holds, over ``frequency`` [Hz], ``output`` and ``channel``:
    ``frf_real``, ``frf_imag`` [output unit / m], ``psd`` [output unit²/Hz, one-sided],
    ``input_psd`` [m²/Hz, one-sided in f], ``rms`` [output unit] and the ``unit`` of each output.
    """

    dataset: Any
    source: str | None = None

    @classmethod
    def build(cls, *, name, speed, spectrum, frequencies, frf, input_psd, channels, outputs,
              units, source=None, wavelength_band=None) -> "ResponseResult":
        import xarray as xr
        f = np.asarray(frequencies, float)
        psd = np.einsum("kyc,ck->yk", np.abs(frf) ** 2, input_psd)
        rms = np.sqrt(np.trapezoid(psd, f, axis=1))
        ds = xr.Dataset(
            {
                "frf_real": (("frequency", "output", "channel"), frf.real),
                "frf_imag": (("frequency", "output", "channel"), frf.imag),
                "psd": (("output", "frequency"), psd),
                "input_psd": (("channel", "frequency"), input_psd, {"units": "m^2/Hz"}),
                "rms": (("output",), rms),
                "unit": (("output",), np.array(units, dtype=str)),
            },
            coords={"frequency": ("frequency", f, {"units": "Hz"}),
                    "output": list(outputs), "channel": list(channels)},
            attrs={"name": name, "speed": float(speed), "speed_units": "m/s",
                   "track_psd": spectrum,
                   "wavelength_band_m": ("none" if wavelength_band is None else
                                         f"{wavelength_band[0]:g}-{wavelength_band[1]:g}"),
                   "description": "linear response to track irregularities; channels "
                                  "uncorrelated, referred to the leading running gear; "
                                  "PSDs one-sided in Hz"})
        ds["frf_real"].attrs["units"] = ds["frf_imag"].attrs["units"] = "output unit / m"
        ds["psd"].attrs["units"] = "output unit^2/Hz"
        ds["rms"].attrs["units"] = "output unit"
        return cls(ds, source)

    @property
    def speed(self) -> float:
        return float(self.dataset.attrs["speed"])

    @property
    def frequencies(self) -> np.ndarray:
        return self.dataset["frequency"].values

    @property
    def output_names(self) -> list[str]:
        return [str(s) for s in self.dataset["output"].values]

    def unit(self, output: str) -> str:
        return str(self.dataset["unit"].sel(output=output).values)

    def frf(self, output: str) -> np.ndarray:
        """Complex FRF of ``output`` to each channel, (n_frequencies, n_channels)."""
        d = self.dataset.sel(output=self._check(output))
        return d["frf_real"].values + 1j * d["frf_imag"].values

    def psd(self, output: str) -> np.ndarray:
        """One-sided response PSD of ``output`` [unit²/Hz]."""
        return self.dataset["psd"].sel(output=self._check(output)).values

    def rms(self, output: str) -> float:
        return float(self.dataset["rms"].sel(output=self._check(output)).values)

    def sensors(self) -> list[str]:
        """Names of the carbody sensors (outputs ``{sensor}.ay`` and ``.az``; running-gear
        frame sensors have ``.ay`` only)."""
        names = set(self.output_names)
        return [n[:-3] for n in self.output_names
                if n.endswith(".ay") and n[:-3] + ".az" in names]

    def sensor_psd(self, sensor: str) -> tuple[np.ndarray, ...]:
        """``(f, psd_x, psd_y, psd_z)`` of a sensor [Hz, (m/s²)²/Hz]; x is not in the lateral/
        vertical linear model, its PSD is zero."""
        if sensor not in self.sensors():
            from ..errors import InputError
            raise InputError("sensor", f"unknown sensor {sensor!r}; expected one of "
                             f"{', '.join(self.sensors()[:6])}, …")
        py, pz = self.psd(f"{sensor}.ay"), self.psd(f"{sensor}.az")
        return self.frequencies, np.zeros_like(py), py, pz

    def mean_comfort(self) -> dict[str, float]:
        """EN 12299 mean comfort N_MV [-] of every sensor from its acceleration PSDs
        (:func:`raildyn.indicators.comfort.mean_comfort_from_psd` with its 95th-percentile
        correction for a stationary Gaussian response; a_x = 0: x is not in this model)."""
        from ..indicators.comfort import mean_comfort_from_psd
        return {s: float(mean_comfort_from_psd(*self.sensor_psd(s), p95_correction=True))
                for s in self.sensors()}

    def _check(self, output: str) -> str:
        if output not in self.output_names:
            from ..errors import InputError
            raise InputError("output", f"unknown output {output!r}; expected one of "
                             f"{', '.join(self.output_names[:6])}, …")
        return output

    def to_json_dict(self) -> dict[str, Any]:
        """The run's conditions (train, track PSD, wavelength band, frequency range) and every
        output's r.m.s. with its unit, N_MV per sensor; units named beside the numbers."""
        attrs = self.dataset.attrs
        f = self.frequencies
        return {"name": str(attrs.get("name", "")), "speed": self.speed, "speed_units": "m/s",
                "track_psd": str(attrs.get("track_psd", "")),
                "wavelength_band_m": str(attrs.get("wavelength_band_m", "none")),
                "frequency_range_hz": [float(f[0]), float(f[-1])],
                "outputs": {n: {"rms": float(r), "unit": str(u)} for n, r, u in
                            zip(self.output_names, self.dataset["rms"].values,
                                self.dataset["unit"].values)},
                "N_MV": self.mean_comfort()}

    def summary(self) -> str:
        """Text table: r.m.s. of every output."""
        ds = self.dataset
        lines = [f"{ds.attrs['name']}: response to {ds.attrs['track_psd']} at "
                 f"{self.speed:g} m/s ({self.speed * 3.6:.0f} km/h), "
                 f"{self.frequencies[0]:g}–{self.frequencies[-1]:g} Hz",
                 f"{'output':<40} {'r.m.s.':>12}  unit"]
        for n, r, u in zip(self.output_names, ds["rms"].values, ds["unit"].values):
            lines.append(f"{n:<40} {r:>12.4g}  {u}")
        nmv = self.mean_comfort()
        if nmv:
            worst = max(nmv, key=nmv.get)
            lines.append("mean comfort N_MV (EN 12299, from the PSDs, a_x = 0): "
                         + ", ".join(f"{k} {v:.3g}" for k, v in nmv.items()))
            lines.append(f"largest N_MV: {nmv[worst]:.3g} at {worst}")
        return "\n".join(lines)

    table = summary

    def to_netcdf(self, path: str | Path) -> Path:
        path = Path(path)
        self.dataset.to_netcdf(path)
        return path

    def plot(self, kind: str = "psd", outputs=None, **kwargs):
        """``"psd"`` (response PSDs) or ``"frf"`` (FRF magnitudes per channel) of the chosen
        outputs (default: the sensors' accelerations at mid car) — see
        :mod:`raildyn.plotting.response`."""
        from ..plotting import response as p
        return p.plot_response(self, kind=kind, outputs=outputs, **kwargs)
