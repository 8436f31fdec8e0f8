"""The benchmarks run (quickly) so that they cannot rot; their numbers are not judged here."""

import json
import subprocess
import sys

from ..conftest import REPO


def test_linear_benchmarks_run_and_report_ratios():
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / "run.py"), "modal",
                           "--quick", "--json"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    row = json.loads(proc.stdout)["modal"][0]
    assert row["states"] == 110 and row["ratio"] > 0 and row["bare_eig_s"] > 0


def test_simulation_benchmark_runs_and_reports_its_keys():
    """``benchmarks/run.py simulate --quick`` (a 1 s demo segment, the scipy baseline, the
    scaling over 7 and 14 running gears, 60 m of irregular track) runs and reports rates,
    CVODE's counters, the scaling slope and the irregular run's rate."""
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / "run.py"), "simulate",
                           "--quick", "--json"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    row = json.loads(proc.stdout)["simulate"][0]
    assert row["demo_status"] == "completed" and row["demo_simulated_s"] == 1.0
    assert row["simulated_s_per_wall_s"] > 0 and row["speedup_vs_baseline"] > 0
    st = row["demo_solver_stats"]
    assert st["steps"] > 0 and st["rhs"] >= st["steps"] and st["jacobians"] >= 1
    assert set(row["wall_s_per_simulated_s"]) == {"7", "14"}
    assert row["scaling_loglog_slope"] == row["scaling_loglog_slope"]      # finite, not NaN
    # the run over irregular track (60 m of it in the quick mode)
    assert row["irregular_status"] == "completed"
    assert row["irregular_simulated_s"] == 2.0 and row["irregular_simulated_s_per_wall_s"] > 0
    assert row["irregular_irregular_rms_m"]["alignment"] > 0
    # the set between power cars on the topology kernel (0.5 s in the quick mode)
    assert row["power_heads_status"] == "completed"
    assert row["power_heads_simulated_s"] == 0.5
    assert row["power_heads_simulated_s_per_wall_s"] > 0


def test_optimise_benchmark_runs_and_reports_its_costs():
    """``benchmarks/run.py optimise --quick``: the 13-car example converges and the gradient
    and eigen-solution times are reported (their ratio is the benchmark's, not judged here)."""
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / "run.py"), "optimise",
                           "--quick", "--json"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    row = json.loads(proc.stdout)["optimise"][0]
    assert row["status"] == "converged" and row["seconds"] > 0
    assert row["eig_solutions"] == 18 and row["eig_s"] > 0 and row["gradient_s"] > 0
    assert row["grad_over_eig"] > 0


def test_response_benchmark_runs_and_reports_its_ratio():
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / "run.py"), "response",
                           "--quick", "--json"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    row = json.loads(proc.stdout)["response"][0]
    assert row["states"] == 110 and row["frequencies"] == 500 and row["outputs"] == 120
    assert row["ratio"] > 0 and row["bare_lu_s"] > 0 and row["target_ratio"] == 2.0


def test_assembly_benchmark_reports_the_loglog_slope():
    """``benchmarks/run.py assembly --quick`` (25, 50, 100 cars) reports a finite slope of the
    assembly time over the car count and the coordinates 4 N − 1 of each train."""
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / "run.py"), "assembly",
                           "--quick", "--json"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    row = json.loads(proc.stdout)["assembly"][0]
    assert row["cars"] == [25, 50, 100]
    assert row["ndof"] == {"25": 103, "50": 203, "100": 403}
    assert row["loglog_slope"] == row["loglog_slope"] and row["largest_assembly_s"] > 0
