"""Direct CVODE backend (compiled callbacks through ctypes) against scikit-sundae's."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from raildyn.errors import InputError
from raildyn.simulation import NonlinearSystem, static_equilibrium
from raildyn.simulation.cvode_direct import DirectCVODE, available
from raildyn.simulation.integrate import _default_atol, integrate
from raildyn.spec.train import parse
from raildyn.track.spec import load_track

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

pytestmark = pytest.mark.skipif(not available()[0], reason=f"direct CVODE: {available()[1]}")


def _system(speed=40.0):
    raw = tomllib.loads((EXAMPLES / "talgo_like_5.toml").read_text())
    end = dict(condition="restrained", lateral_stiffness=2e6, lateral_damping=2e5,
               yaw_stiffness=5e7, yaw_damping=1e6)
    raw["rear_end"], raw["front_end"] = dict(end), dict(end)
    system = NonlinearSystem(parse(raw), load_track(EXAMPLES / "curve_R1500.toml"), speed)
    x0 = static_equilibrium(system, 0.0).copy()
    x0[system.coords.u(2)] += 2e-3          # a running gear pushed towards its flange
    return system, x0


def test_direct_backend_runs_the_same_cvode_as_scikit_sundae():
    """Same integrator, same kernel, same tolerances: over a flange-contact transient both
    backends stay within the same global error of a tight-tolerance reference (rtol 1e-9,
    atol 1e-3 of the default), and that error falls when the tolerances are tightened
    (convergence: their step sequences differ only by the direct backend's Jacobian reuse).
    The direct backend reports CVODE's counters."""
    system, x0 = _system()
    atol = _default_atol(system)
    n = system.coords.ndof

    def run(backend, factor=1.0, rtol=1e-6):
        return integrate(system, x0, 1.0, output_rate=50.0, backend=backend, rtol=rtol,
                         atol=atol * factor)

    ref = run("direct", 1e-3, 1e-9)["x"]
    for backend in ("direct", "sksundae"):
        err = {f: np.abs(run(backend, f)["x"] - ref) for f in (1.0, 0.1)}
        pos, vel = err[1.0][:, :n].max(), err[1.0][:, n:2 * n].max()
        assert pos < 1e-4 and vel < 1e-4, (backend, pos, vel)        # [m, rad], [m/s]
        assert err[0.1][:, :2 * n].max() < 0.5 * err[1.0][:, :2 * n].max(), backend
    direct = run("direct")
    st = direct["solver_stats"]
    assert direct["backend"] == "cvode-direct"
    sks = run("sksundae")
    assert sks["backend"] == "cvode" and sks["solver_stats"] == {}
    np.testing.assert_allclose(direct["wheel"][..., 0], sks["wheel"][..., 0], rtol=1e-3)
    assert st["steps"] > 0 and st["rhs"] >= st["steps"] and st["newton_iterations"] > 0
    # the Jacobian is reused: far fewer evaluations than steps
    assert 1 <= st["jacobians"] < st["steps"] / 10


def test_runs_are_reproducible():
    """The kernel's warm starts (normal forces, creep slopes) are reset at every run: two
    runs from the same state are identical to the last bit."""
    system, x0 = _system()
    a = integrate(system, x0, 0.5, output_rate=50.0)["x"]
    integrate(system, x0 + 1e-4, 0.3, output_rate=50.0)      # leaves other warm starts
    b = integrate(system, x0, 0.5, output_rate=50.0)["x"]
    assert np.array_equal(a, b)


def test_solver_failure_is_reported_with_its_meaning():
    """A CVODE failure comes back as a named flag with what it means (here: too few internal
    steps allowed for the output interval)."""
    system, x0 = _system()
    with DirectCVODE(system, x0, rtol=1e-6, atol=_default_atol(system), max_num_steps=3) as cv:
        flag, _ = cv.advance(0.5)
        assert flag < 0
        assert cv.flag_name(flag).startswith("CV_TOO_MUCH_WORK: the solver took the maximum")


def test_backend_option_is_checked():
    system, x0 = _system()
    with pytest.raises(InputError, match="backend"):
        integrate(system, x0, 0.1, backend="fortran")
    with pytest.raises(InputError, match="backend.*coloured Jacobian"):
        integrate(system, x0, 0.1, backend="direct", jacobian="difference-quotient")


def test_compiled_output_record_equals_diagnostics():
    """The integrator's compiled output step stores what :meth:`NonlinearSystem.diagnostics`
    returns (accelerations, wheel and rodal quantities), to the normal-force Newton's
    tolerance (the second call starts from the first one's forces)."""
    system, x0 = _system()
    x = x0.copy()
    x[system.arrays["pos_v"]] += 1e-3
    n_out, n = 3, system.train.n_rodales
    X = np.zeros((n_out, system.n_states))
    XD = np.zeros_like(X)
    W = np.zeros((n_out, n, 2, system._diag_w.shape[2]))
    R = np.zeros((n_out, n, system._diag_r.shape[1]))
    system.record(0.7, x, 1, X, XD, W, R)
    xd, dw, dr, _ = system.diagnostics(0.7, x)
    assert np.array_equal(X[1], x)
    np.testing.assert_allclose(XD[1], xd, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(W[1], dw, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(R[1], dr, rtol=1e-9, atol=1e-15)
    assert not X[0].any() and not X[2].any()


def test_kernel_error_stops_cvode_with_a_named_failure():
    """An error inside the compiled right-hand side (here a division by a zero car length) is
    a CVODE failure, not a silent success with a half-written derivative."""
    system, x0 = _system()
    with DirectCVODE(system, x0, rtol=1e-6, atol=_default_atol(system)) as cv:
        system.arrays["cars"][:, 0] = 0.0
        flag, _ = cv.advance(0.1)
    assert flag < 0
    assert "RHSFUNC" in cv.flag_name(flag) and "model kernel" in cv.flag_name(flag)


def test_state_size_and_band_option_are_checked():
    system, x0 = _system()
    with pytest.raises(InputError, match="x0.*states"):
        integrate(system, x0[:-1], 0.1)
    with pytest.raises(ValueError, match="states"):
        DirectCVODE(system, np.append(x0, 0.0), rtol=1e-6, atol=1e-7)
    with pytest.raises(InputError, match="jacobian_band_stations"):
        NonlinearSystem(system.train, system.track, 40.0, jacobian_band_stations=-1)
