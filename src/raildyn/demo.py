"""``make demo``: the main jobs on the shipped examples, with their outputs in ``out/demo``.

1. modes at 50 m/s and stability from 10 to 150 m/s of the 13-car Talgo-type set between two
   power cars (examples/talgo_like_13_power_heads.toml), with one line comparing its
   stability with the free-ended set's (examples/talgo_like_13.toml);
2. the solid-wheelset rig (validation case);
3. S1002/UIC60 1:40 contact geometry and equivalent conicity;
4. the nonlinear run of the set between power cars through the R 1500 m curve at
   a_nc = 1.2 m/s² (examples/curve_R1500.toml, its initial straight lengthened to hold the
   211 m consist);
5. the inter-car yaw study (kψ × dψ, 25 cases, in parallel);
6. the design optimisation of the 13-car set with restrained ends (examples/optimise_13_car.toml);
7. the ride comfort of the optimised design from its linear response to B176 high-level track;
8. the EN 14363-style assessment runs of the same design over 2 km of that irregular track;
9. one self-contained HTML report of all of it.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import raildyn

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def _step(title: str) -> float:
    print(f"\n=== {title} ===", flush=True)
    return time.perf_counter()


def _done(t0: float) -> None:
    print(f"({time.perf_counter() - t0:.1f} s)", flush=True)


def main(out: Path = ROOT / "out" / "demo") -> int:
    out.mkdir(parents=True, exist_ok=True)
    # (a silent step of minutes would look hung: say so once, up front)
    print("On a new machine the first run also compiles the simulation kernels into numba's "
          "cache (about 2 minutes on 2 cores, in the rig's bifurcation, the curve run and the "
          "assessment runs); later runs take under 2 minutes.", flush=True)
    train = raildyn.load(EXAMPLES / "talgo_like_13.toml")
    heads = raildyn.load(EXAMPLES / "talgo_like_13_power_heads.toml")

    t0 = _step("Modes of the 13-car set between two power cars at 50 m/s")
    m = raildyn.modes(heads, 50.0)
    print(m.table())
    from raildyn.plotting.modal import save_modal_figures, save_stability_figures
    m.to_netcdf(out / "modes.nc")
    for p in save_modal_figures(m, out):
        print(f"wrote {p}")
    _done(t0)

    t0 = _step("Stability of the 13-car set between two power cars, 10-150 m/s")
    s = raildyn.stability(heads, "10:150:1")
    print(s.table())
    s.to_netcdf(out / "stability.nc")
    for p in save_stability_figures(s, out):
        print(f"wrote {p}")
    free = raildyn.stability(train, "10:150:1")
    print(f"stability, between power cars: {s.message()} | free-ended set: {free.message()}")
    _done(t0)

    t0 = _step("Solid wheelset rig (validation case), 5-150 m/s")
    rig = raildyn.stability(raildyn.load(EXAMPLES / "wheelset_rig.toml"), "5:150:1")
    print(rig.message())
    _done(t0)

    t0 = _step("Nonlinear critical speed of the rig: bifurcation diagram 100-124 m/s")
    from raildyn.nonlinear_stability import bifurcation_diagram
    bif = bifurcation_diagram(raildyn.load(EXAMPLES / "wheelset_rig.toml"),
                              np.arange(100.0, 124.1, 4.0), contact="joly",
                              creep_law="johnson-vermeulen", workers=2)
    print(bif.summary())
    (out / "critical").mkdir(exist_ok=True)
    bif.to_netcdf(out / "critical" / "critical_speed_bifurcation.nc")
    bif.plot().savefig(out / "critical" / "critical_speed_bifurcation.png", dpi=110)
    _done(t0)

    t0 = _step("Contact geometry: S1002 wheels on UIC60 1:40 rails, gauge 1.435 m")
    from raildyn.contact.conicity import analyse_contact
    contact = analyse_contact("S1002", "UIC60", gauge=1.435, r0_left=0.44)
    summary = contact.summary()
    con = contact.conicity
    print("amplitude [mm]  " + "".join(f"{a:7.0f}" for a in range(1, 8)))
    print("tan(gamma_e)    " + "".join(
        f"{con.tan_gamma_e[abs(con.amplitude - a * 1e-3).argmin()]:7.3f}" for a in range(1, 8)))
    onset = summary["flange_contact_onset_m"]
    print(f"flange contact from u = {onset['left'] * 1e3:.2f} mm (left), "
          f"{onset['right'] * 1e3:.2f} mm (right)")
    for p in contact.write(out / "contact"):
        print(f"wrote {p}")
    _done(t0)

    t0 = _step("Nonlinear run: the set between power cars through the R 1500 m curve at "
               "a_nc = 1.2 m/s^2")
    curve = EXAMPLES / "curve_R1500_power_heads.toml"
    print(f"{curve.name}: curve_R1500.toml with an initial straight that holds the "
          f"{max(heads.station_x):.0f} m between the consist's end running gears")
    sim = raildyn.simulate(heads, curve, alat=1.2, progress=sys.stderr.isatty())
    print(sim.table())
    (out / "sim").mkdir(exist_ok=True)
    sim.to_netcdf(out / "sim" / "simulation.nc")
    for p in sim.save_figures(out / "sim"):
        print(f"wrote {p}")
    _done(t0)

    t0 = _step("Study: inter-car yaw stiffness x damping (25 cases, 2 workers)")
    from raildyn.studies import study
    import shutil
    from raildyn.plotting.studies import save_study_figures
    shutil.rmtree(out / "study", ignore_errors=True)    # a fresh study each demo run
    st = study(EXAMPLES / "study_intercar_yaw.toml", workers=2, out=out / "study")
    print(st.table())
    st.to_netcdf(out / "study" / "study.nc")
    for p in save_study_figures(st.to_dataset(), out / "study"):
        print(f"wrote {p}")
    _done(t0)

    t0 = _step("Design optimisation: 13-car set, restrained ends, zeta >= 0.05 over 10-61 m/s")
    opt = raildyn.optimise(None, EXAMPLES / "optimise_13_car.toml", out=out / "optimise")
    print(opt.table())
    opt.to_netcdf(out / "optimise" / "optimise.nc")
    for p in opt.save_figures(out / "optimise"):
        print(f"wrote {p}")
    nominal = raildyn.load(EXAMPLES / "talgo_like_13.toml", opt.fixed)
    for name, system in (("before", nominal), ("after", raildyn.load(opt.design_file))):
        print(f"critical speed {name}, 10-150 m/s: "
              f"{raildyn.stability(system, '10:150:1').message()}")
    _done(t0)

    t0 = _step("Ride comfort from the linear response: the optimised design at 120 and 200 km/h "
               "on ERRI B176 high-level track")
    design = raildyn.load(opt.design_file)
    (out / "response").mkdir(exist_ok=True)
    linear_nmv = {}
    for kmh in (120, 200):
        resp = raildyn.response(design, kmh / 3.6, track_psd="B176-high")
        resp.to_netcdf(out / "response" / f"response_{kmh}kmh.nc")
        nmv = resp.mean_comfort()
        worst = max(nmv, key=nmv.get)
        mid = [s for s in nmv if s.endswith(".mid")]
        linear_nmv[kmh] = (nmv[worst], worst)
        print(f"{kmh} km/h: N_MV (EN 12299, from the response PSDs) mid-car "
              f"{min(nmv[s] for s in mid):.2f}-{max(nmv[s] for s in mid):.2f}, largest "
              f"{nmv[worst]:.2f} at {worst}; r.m.s. there: lateral "
              f"{resp.rms(worst + '.ay'):.3f} m/s^2, vertical {resp.rms(worst + '.az'):.3f} m/s^2")
    _done(t0)

    t0 = _step("Assessment runs: the optimised design at 120 and 200 km/h over 2 km of B176 "
               "high-level track (nonlinear, EN 14363-style)")
    from raildyn.assessment import assess
    shutil.rmtree(out / "assess", ignore_errors=True)
    (out / "assess").mkdir()
    verdict = assess(design, EXAMPLES / "straight_irregular_b176_high.toml",
                     [120 / 3.6, 200 / 3.6])
    print(verdict.table())
    for p in verdict.save_figures(out / "assess"):
        print(f"wrote {p}")
    row = verdict.to_json_dict()["speeds"][0]
    if "N_MV" in row:
        value, where = linear_nmv[120]
        print(f"120 km/h: N_MV {row['N_MV']['value']:.2f} ({row['N_MV']['where']}) from the "
              f"nonlinear run against {value:.2f} ({where}) from the linear response")
    _done(t0)

    t0 = _step("HTML report")
    from raildyn.report import write_report
    report = write_report([out, out / "critical", out / "sim", out / "study", out / "optimise",
                           out / "response", out / "assess"],
                          out / "report.html",
                          train=EXAMPLES / "talgo_like_13_power_heads.toml",
                          title="raildyn demo: Talgo-like 13-car set between power cars")
    _done(t0)

    print(f"\nResults are in {out}\nReport: {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
