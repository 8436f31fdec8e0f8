"""Nonlinear model of the wheelset test rig on the topology kernel.

The classical validation case of wheelset hunting (Wickens; thesis eq. 3.5, §3.5.1.1, fig.
3.21–3.23) run in the time domain: the rig's topology (:mod:`raildyn.model.builders.rig`: one
wheelset or single-axle running gear, its roll and vertical from the rigid contact, a
``frame_restraint`` lateral and yaw spring–damper to the fixed frame; the model of
``raildyn.assemble(rig)``) on the one compiled kernel of every vehicle,
:mod:`raildyn.simulation.topology_kernel` (:class:`~raildyn.simulation.topology_system.
TopologySystem`, whose docstrings state the laws). :class:`RigSystem` is a thin adapter that
keeps the rig's interface (state x = [u, ψ, u̇, ψ̇] [m, rad, m/s, rad/s], a speed per call)
and sets the kernel's rig options:

* **contact** ``"table"``: the rigid contact table of the wheel and rail profiles (default
  S1002 on UIC60 1:40, gauge 1.435 m, the rig's r0; without the trains' smoothing of the
  contact jumps), Hertz and a creep law by name; ``"joly"``: Joly's geometry (eq. 3.4) with
  the Kalker coefficients of the rig's ``[contact]`` table: ``kalker-linear`` is exactly the
  linear law and ``johnson-vermeulen`` / ``shen-hedrick-elkins`` saturate the same forces with
  the Johnson–Vermeulen curve at μN (kernel option ``joly_saturation``).
* **axle load** W (the rig's ``axle_load``, a dead vertical load on the axle, weight
  included): the normal forces carry W and the gravitational stiffness is −W ∂w/∂u (the
  kernel's ``body_fz`` of a rig model).
* **normal forces** with the accelerations of a first pass in the multipliers (kernel option
  ``normal_passes = 2``), as the rig always ran.
* **solid axle** (spin V/r_c, longitudinal creep) or **independent wheels** (``rig.wheels``).
* **speed** V(t) = max(V0 + a t, 0.5 m/s) (a = 0 a fixed speed, a < 0 the deceleration ramp
  of the nonlinear critical speed, GENSYS style; kernel fields ``speed``, ``acceleration``,
  ``speed_min``); the wheel spin follows V(t) (no longitudinal dynamics: the rig's rollers
  impose the speed).

The rig runs on a straight track (the rollers), which the adapter builds. With Joly's
geometry and ``kalker-linear`` the Jacobian of this right-hand side at rest equals the linear
rig model's state matrix A(V) (tested).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from ..contact.creep import LAW_IDS
from ..errors import InputError
from ..spec.train import NonlinearData, Rig
from . import topology_kernel as tk

__all__ = ["RigSystem", "RigRun", "simulate_rig", "RIG_CONTACT_MODELS", "RIG_LAW_IDS",
           "DIAG_RIG_WHEEL"]

RIG_CONTACT_MODELS = ("table", "joly")
"""``table``: contact tables from the wheel and rail profiles, Hertz and a creep law;
``joly``: Joly's geometry and the rig's linear Kalker coefficients (saturated or not)."""

RIG_LAW_IDS = LAW_IDS
"""Creep laws the rig runs by name. With ``contact="joly"`` only ``none``,
``kalker-linear``, ``johnson-vermeulen`` and ``shen-hedrick-elkins`` apply."""

#: Per-wheel diagnostics (wheel 0 left, 1 right): normal force, vertical force on the rail,
#: lateral force on the rail (+ towards the field side), contact angle, creepages, forces.
DIAG_RIG_WHEEL = ("N", "Q", "Y", "contact_angle", "xi", "eta", "spin", "X", "T", "M")
_DIAG_COLS = np.array([tk.DIAG_WHEEL.index(c) for c in DIAG_RIG_WHEEL])
_V_MIN = 0.5


def _law_id(creep_law, contact):
    if not isinstance(creep_law, str):
        raise InputError("creep_law", f"got {creep_law!r}; the rig kernel calls its laws by "
                         f"name: {', '.join(RIG_LAW_IDS)}")
    name = creep_law.replace("_", "-")
    if name not in RIG_LAW_IDS:
        raise InputError("creep_law", f"got {creep_law!r}; expected one of "
                         f"{', '.join(RIG_LAW_IDS)}")
    if contact == "joly" and name in ("fastsim", "polach"):
        raise InputError("creep_law", f"got {creep_law!r} with contact='joly'; Joly's contact "
                         "uses the rig's Kalker coefficients: none, kalker-linear, "
                         "johnson-vermeulen or shen-hedrick-elkins")
    return name, RIG_LAW_IDS[name]


def _positive(name, value, minimum=0.0):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and value > minimum):
        raise InputError(name, f"got {value!r}; expected a finite number > {minimum:g}")
    return float(value)


@dataclass(eq=False)
class RigSystem:
    """The nonlinear rig model (module docstring), ready for integration.

    Parameters
    ----------
    rig : Rig
        Validated rig description (``raildyn.load`` of a file with a ``[rig]`` table).
    contact : {"table", "joly"}
        Contact model (:data:`RIG_CONTACT_MODELS`).
    creep_law : str
        A name of :data:`RIG_LAW_IDS` (default Shen–Hedrick–Elkins).
    wheel_profile, rail_profile : str
        Profiles of the contact table (shipped names or files), ``contact="table"`` only.
    gauge : float
        Track gauge [m]. ``inclination``: rail inclination "none", "1/20" or "1/40".
    flange_back : float
        Distance between the flange backs [m].
    u_max : float
        Half range of the contact table [m]; a run stops when |u| leaves it (flange climb).
    friction : float
        μ [-]. ``young_modulus``, ``shear_modulus`` [Pa], ``poisson_ratio`` [-],
        ``kalker_correction`` [-]: Hertz and Kalker data (table contact).

    The rig description has no ``[nonlinear]`` table, so these are arguments with the values of
    the train's ``[nonlinear]`` defaults. ``system`` is the
    :class:`~raildyn.simulation.topology_system.TopologySystem` of the rig (at 1 m/s; each
    call takes its speed from the kernel data of :meth:`with_speed`).
    """

    rig: Rig
    contact: str = "table"
    creep_law: str = "shen-hedrick-elkins"
    wheel_profile: str = "S1002"
    rail_profile: str = "UIC60"
    gauge: float = 1.435
    inclination: str = "1/40"
    flange_back: float = 1.360
    u_max: float = 0.012
    friction: float = 0.3
    young_modulus: float = 2.1e11
    shear_modulus: float = 8.0e10
    poisson_ratio: float = 0.28
    kalker_correction: float = 0.7
    system: object = field(default=None, repr=False)

    def __post_init__(self):
        rig = self.rig
        if not isinstance(rig, Rig):
            raise InputError("rig", f"got {type(rig).__name__}; expected a rig description "
                             "(a TOML file with a [rig] table)")
        if self.contact not in RIG_CONTACT_MODELS:
            raise InputError("contact", f"got {self.contact!r}; expected one of "
                             f"{', '.join(RIG_CONTACT_MODELS)}")
        self.creep_law_name, self.law = _law_id(self.creep_law, self.contact)
        _positive("friction", self.friction)
        from ..contact.profiles import check_profile_source
        check_profile_source(self.wheel_profile, "wheel_profile")
        check_profile_source(self.rail_profile, "rail_profile")
        from ..model.assembly import assemble
        from ..track.spec import parse_track
        from .topology_system import TopologySystem
        model = assemble(rig)
        self.geometry = model.geometry
        nlp = NonlinearData(wheel_profile=self.wheel_profile, flange_back=self.flange_back,
                            young_modulus=self.young_modulus,
                            shear_modulus=self.shear_modulus,
                            poisson_ratio=self.poisson_ratio,
                            kalker_correction=self.kalker_correction, friction=self.friction,
                            creep_law=self.creep_law_name, u_max=self.u_max)
        rollers = parse_track({"name": "rig rollers", "gauge": float(self.gauge),
                               "rails": {"profile": self.rail_profile,
                                         "inclination": self.inclination},
                               "segments": [{"type": "straight", "length": 100.0}]})
        try:
            self.system = TopologySystem(model, rollers, 1.0, contact=self.contact,
                                         creep_law=self.creep_law_name, nonlinear=nlp,
                                         speed_min=_V_MIN, joly_saturation=True,
                                         normal_passes=2, jump_smoothing=0.0)
        except InputError as exc:
            if exc.path.startswith("nonlinear.wheel_profile"):
                raise InputError("wheel_profile", exc.message) from None
            raise
        self.table = self.system.table
        s = self.system
        # the rig's state [u, ψ, u̇, ψ̇] in the kernel's state order and back
        self._to_kernel = np.concatenate([s.arrays["pos_q"], s.arrays["pos_v"]])
        self._from_kernel = np.argsort(self._to_kernel)
        self._kd = tk.kernel_struct(s.data._replace(speed=50.0))

    n_states = 4
    state_names = ("lateral_displacement", "yaw", "lateral_velocity", "yaw_rate")
    state_units = ("m", "rad", "m/s", "rad/s")

    @property
    def u_limit(self) -> float:
        """|u| beyond which the contact is undefined [m] (table range; inf for Joly)."""
        return float(self.table.u[-1]) if self.table is not None else math.inf

    def with_speed(self, speed, acceleration=0.0):
        """Kernel data for V(t) = max(speed + acceleration t, 0.5 m/s) [m/s, m/s²]."""
        return tk.kernel_struct(self.system.data._replace(
            speed=float(speed), acceleration=float(acceleration)))

    def to_kernel(self, x) -> np.ndarray:
        """The kernel's state of the rig's state x = [u, ψ, u̇, ψ̇]."""
        out = np.empty(4)
        out[self._to_kernel] = np.asarray(x, float)
        return out

    def from_kernel(self, xk) -> np.ndarray:
        """The rig's state [u, ψ, u̇, ψ̇] of the kernel's state (last axis)."""
        return np.asarray(xk)[..., self._to_kernel]

    def fun(self, t, x, fp=None):
        """dx/dt at (t, x) [m/s, rad/s, m/s², rad/s²] (solve_ivp signature; ``fp`` from
        :meth:`with_speed`)."""
        out = np.empty(4)
        tk.rhs(float(t), self.to_kernel(x), self._kd if fp is None else fp, out, 0, False)
        return self.from_kernel(out)

    def diagnostics(self, t, x, fp):
        """Per-wheel contact quantities (2, len(DIAG_RIG_WHEEL)) and the lift-off count (the
        normal forces with the accelerations)."""
        xk = self.to_kernel(x)
        xdot = np.empty(4)
        tk.rhs(float(t), xk, fp, xdot, 1, False)
        n = tk.rhs(float(t), xk, fp, xdot, -1, False)
        return self.system.data.diag_w[0][:, _DIAG_COLS].copy(), n

    def jacobian(self, speed, x=None, h=1e-7):
        """Central-difference Jacobian ∂f/∂x at state ``x`` (default rest) and speed V."""
        fp = self.with_speed(_positive("speed", speed))
        x = np.zeros(4) if x is None else np.asarray(x, float)
        J = np.empty((4, 4))
        for i in range(4):
            dx = np.zeros(4)
            dx[i] = h
            J[:, i] = (self.fun(0.0, x + dx, fp) - self.fun(0.0, x - dx, fp)) / (2 * h)
        return J

    def eigenvalues(self, speed) -> np.ndarray:
        """Eigenvalues of the Jacobian at rest [1/s]: the model's own linearisation."""
        return np.linalg.eigvals(self.jacobian(speed))

    def linear_critical_speed(self, v_min=1.0, v_max=200.0, tol=1e-3):
        """Lowest speed [m/s] where an eigenvalue of the Jacobian at rest crosses σ = 0
        (scan in 1 m/s steps, then Brent); None when stable over [v_min, v_max]."""
        import scipy.optimize
        sig = lambda v: float(np.max(self.eigenvalues(v).real))   # noqa: E731
        grid = np.arange(v_min, v_max + 1e-9, 1.0)
        s = np.array([sig(v) for v in grid])
        bad = np.flatnonzero(s > 0)
        if bad.size == 0:
            return None
        k = int(bad[0])
        if k == 0:
            return float(grid[0])
        return float(scipy.optimize.brentq(sig, grid[k - 1], grid[k], xtol=tol))


@dataclass(eq=False)
class RigRun:
    """A rig time history: times [s], states (n, 4), speed V(t) [m/s], status, message."""

    t: np.ndarray
    x: np.ndarray
    speed: np.ndarray
    status: str
    message: str
    wall_s: float

    @property
    def u(self) -> np.ndarray:
        return self.x[:, 0]

    def to_dataset(self):
        import xarray as xr
        ds = xr.Dataset(coords={"time": ("time", self.t, {"units": "s"})})
        names = RigSystem.state_names
        for i, (n, un) in enumerate(zip(names, RigSystem.state_units)):
            ds[f"wheelset_{n}"] = ("time", self.x[:, i], {"units": un})
        ds["speed"] = ("time", self.speed, {"units": "m/s"})
        ds.attrs.update(status=self.status, message=self.message)
        return ds


def simulate_rig(system: RigSystem, speed, t_end, *, initial_state=None, acceleration=0.0,
                 output_rate=200.0, rtol=1e-7, atol=None, max_step=0.0):
    """Integrate the rig with CVODE (BDF) from ``initial_state`` (default rest).

    Parameters
    ----------
    system : RigSystem
    speed : float
        V0 [m/s] at t = 0.
    t_end : float
        Simulated time [s].
    initial_state : array (4,), optional
        [u, ψ, u̇, ψ̇] [m, rad, m/s, rad/s] at t = 0.
    acceleration : float
        dV/dt [m/s²] (negative: deceleration ramp). V stays above 0.5 m/s.
    output_rate : float
        Output points per second [Hz].
    rtol, atol : float
        CVODE tolerances (atol default 1e-9 on positions, 1e-7 on velocities).

    Returns
    -------
    RigRun
        ``status`` "completed", ``"table_range"`` (|u| beyond the contact table: flange
        climbing), ``"lift_off"`` or ``"solver_failure"``; the outputs up to the stop.
    """
    from sksundae.cvode import CVODE
    v0 = _positive("speed", speed)
    if v0 > 200.0:
        raise InputError("speed", f"got {speed!r} m/s; expected at most 200 m/s")
    t_end = _positive("t_end", t_end)
    rate = _positive("output_rate", output_rate)
    if isinstance(acceleration, bool) or not isinstance(acceleration, (int, float)) or \
            not math.isfinite(acceleration):
        raise InputError("acceleration", f"got {acceleration!r}; expected a number in m/s^2")
    fp = system.with_speed(v0, float(acceleration))
    x0 = np.zeros(4) if initial_state is None else np.asarray(initial_state, float)
    if x0.shape != (4,) or not np.all(np.isfinite(x0)):
        raise InputError("initial_state", f"got {initial_state!r}; expected 4 finite numbers "
                         "[u m, psi rad, u' m/s, psi' rad/s]")
    if abs(x0[0]) >= system.u_limit:
        raise InputError("initial_state", f"u = {x0[0]:g} m is beyond the contact table "
                         f"(±{system.u_limit:g} m)")
    if atol is None:
        atol = np.array([1e-9, 1e-9, 1e-7, 1e-7])
    atol = system.to_kernel(np.broadcast_to(np.asarray(atol, float), (4,)))
    n_out = int(math.floor(t_end * rate + 1e-9)) + 1
    times = np.arange(n_out) / rate
    kernel_rhs = tk.rhs
    system.system.reset()

    def rhs(t, y, yp):
        # scikit-sundae's y is read-only: a writeable copy keeps the kernel's one compiled
        # array type (a read-only one compiles rhs and _forces anew, ~1 min on 2 cores)
        kernel_rhs(t, y.copy(), fp, yp, 0, False)

    lim = system.u_limit
    X = np.zeros((n_out, 4))
    X[0] = x0
    status, message = "completed", "the run reached t_end"
    k_done = 1
    t0 = _time.perf_counter()
    solver = CVODE(rhs, method="BDF", rtol=rtol, atol=atol, max_num_steps=100000,
                   max_step=max_step)
    solver.init_step(0.0, system.to_kernel(x0))
    for k in range(1, n_out):
        res = solver.step(times[k])
        if not res.success:
            status, message = "solver_failure", str(res.message)
            break
        X[k] = system.from_kernel(np.asarray(res.y, float).ravel())
        k_done = k + 1
        if not np.all(np.isfinite(X[k])):
            status, message = "solver_failure", "the state is not finite"
            break
        if abs(X[k, 0]) > lim:
            status, message = "table_range", (f"|u| = {abs(X[k, 0]) * 1e3:.2f} mm beyond the "
                                              f"contact table (±{lim * 1e3:.1f} mm): flange "
                                              "climbing")
            break
    t = times[:k_done]
    V = np.maximum(v0 + acceleration * t, _V_MIN)
    return RigRun(t=t, x=X[:k_done], speed=V, status=status, message=message,
                  wall_s=_time.perf_counter() - t0)
