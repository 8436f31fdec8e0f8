"""Set-up of the nonlinear model: flat arrays for the numba kernel, state layout, diagnostics.

:class:`NonlinearSystem` takes a train, a track and a speed and precomputes everything the
kernel :func:`raildyn.simulation.nonlinear.rhs_core` needs (nothing is allocated per call except
the frame angles). The body and element data come from the same description and the same
kinematic maps as the linear model (:func:`raildyn.model.assembly.assemble`): the constant part
of the mass matrix is the linear model's, without its rodal roll term I_x κ² (the kernel adds
m Γw′² + I_x Γθ′² at the current u).

State vector (ordered by station so that the Jacobian is banded): for station j the
coordinates of E_j and rodal j (y_j, z_j, φ_j, u_j; no φ at the leading coupling), their
velocities, then the internal states held there (two Nishimura states of rodal j, the damper
stroke of joint j).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..errors import InputError
from ..model.assembly import assemble, guidance_rows
from ..model.coordinates import TrainCoordinates
from ..spec.train import Train
from ..track.alignment import build_alignment
from ..track.spec import Track
from . import nonlinear as nl
from .events import CONTACT_CHECKS

__all__ = ["NonlinearSystem", "contact_table_for", "kernel_table", "CONTACT_MODELS"]

CONTACT_MODELS = ("table", "joly")
"""``table``: rigid contact tables from the wheel and rail profiles with Hertz and a creep law;
``joly``: Joly's geometry and Kalker's linear law with the coefficients of the train's
``[contact]`` table (the linear model's contact, for cross-checks)."""


@lru_cache(maxsize=8)
def _table(wheel, rail, gauge, r0, flange_back, inclination, u_max, jump_smoothing=1e-4,
           wheel_format=(None, None), rail_format=(None, None)):
    # contact jumps spread over 0.1 mm of u (raildyn.contact.geometry.smooth_contact_jumps):
    # Γw rises at most 0.084 mm above the rigid one at the S1002/UIC60 flange jump, below
    # the elastic approach; the demo needs about 4700 instead of 6900 RHS calls
    from ..contact.geometry import compute_contact_table
    from ..contact.profiles import resolve_profile
    # (units, z axis) of plain y, z files, each profile its own
    wheel = resolve_profile(wheel, "wheel", units=wheel_format[0], z_axis=wheel_format[1])
    rail = resolve_profile(rail, "rail", units=rail_format[0], z_axis=rail_format[1])
    return compute_contact_table(wheel, rail, gauge=gauge, r0_left=r0, flange_back=flange_back,
                                 inclination=inclination, u_max=u_max,
                                 jump_smoothing=jump_smoothing)


@lru_cache(maxsize=4)
def _external_table(path, fmt, young_modulus, poisson_ratio):
    from ..contact.external import read_external_table, rigid_contact_table
    try:
        return rigid_contact_table(read_external_table(path, fmt), young_modulus,
                                   poisson_ratio)
    except InputError as exc:
        where = f"{exc.path}: " if exc.path else ""
        raise InputError("nonlinear.contact_table", f"{path}: {where}{exc.message}") from None


def contact_table_for(train: Train, track: Track, jump_smoothing: float = 1e-4):
    """Rigid contact table of the train's wheels on the track's rails (cached).

    With ``[nonlinear] contact_table`` set, the table of another tool instead
    (:func:`raildyn.contact.external.rigid_contact_table`, with the description's E and ν
    for its Hertz curvatures; its own spline, no jump smoothing): the track's rails, gauge
    and inclination and the wheel profile do not enter.

    The track's ``rails.inclination`` is the target inclination of the rails
    (:func:`raildyn.contact.profiles.incline_rail`): the shipped UIC60, drawn canted 1:40, is
    left as it is for "1/40" and un-canted for "none". ``jump_smoothing`` [m]: width over
    which the contact jumps are spread (0: the rigid table's jumps, as the rig runs).
    """
    data = train.nonlinear
    if getattr(data, "contact_table", None) is not None:
        return _external_table(data.contact_table, data.contact_table_format,
                               float(data.young_modulus), float(data.poisson_ratio))
    rail = track.rail_profile
    try:
        table = _table(data.wheel_profile, rail, float(track.gauge), float(train.contact.r0),
                       float(data.flange_back), track.rail_inclination, float(data.u_max),
                       float(jump_smoothing),
                       (getattr(data, "wheel_profile_units", None),
                        getattr(data, "wheel_profile_z_axis", None)),
                       tuple(getattr(track, "rail_profile_format", (None, None))))
    except InputError:
        raise
    except Exception as exc:   # profile files that cannot be read or placed
        raise InputError("nonlinear.wheel_profile", f"cannot build the contact table of "
                         f"{data.wheel_profile!r} on {rail!r}: {exc}") from None
    for side in ("left", "right"):
        for kind in ("curvature_x", "curvature_y"):
            col = table.data[f"{kind}_{side}"]
            if not np.all(col > 0):
                raise InputError("nonlinear.wheel_profile", f"the contact table of "
                                 f"{data.wheel_profile!r} on {rail!r} has a non-positive "
                                 f"{kind.replace('_', ' ')} ({float(col.min()):.3g} 1/m, "
                                 f"{side} wheel): Hertz's theory needs convex contact")
    return table


def kernel_table(table):
    """Coefficients of the table's Akima splines for the kernel, with Γw′ and Γθ′ appended.

    Returns (x0, dx, coeffs (4, n_intervals, N_TABLE_COLUMNS)): the columns of
    :data:`raildyn.contact.geometry.SMOOTHED` and then the derivatives of w and θ written as
    cubics (zero leading coefficient), so that
    :func:`raildyn.contact.geometry.evaluate_ppoly_uniform_into` returns Γ′ as their values
    and Γ″ as their derivatives.
    """
    x0, dx, c, names = table.kernel_arrays()
    d = np.zeros((4, c.shape[1], 2))
    for i, col in enumerate((names.index("w"), names.index("theta"))):
        d[1, :, i] = 3.0 * c[0, :, col]
        d[2, :, i] = 2.0 * c[1, :, col]
        d[3, :, i] = c[2, :, col]
    coeffs = np.ascontiguousarray(np.concatenate([c, d], axis=2))
    assert coeffs.shape[2] == nl.N_TABLE_COLUMNS
    return x0, dx, coeffs


def _law(creep_law):
    """Creep-law name and kernel number (``"none"``: no tangential forces)."""
    from ..contact.creep import CREEP_LAWS, get_creep_law
    if isinstance(creep_law, str) and creep_law == "none":
        return "none", 0
    law = get_creep_law(creep_law)
    name = next((k for k, v in CREEP_LAWS.items() if v is law), None)
    if name is None or name not in nl.LAW_IDS:
        raise InputError("creep_law", f"got {creep_law!r}; the simulation kernel runs the "
                         f"compiled laws {', '.join(nl.LAW_IDS)} (by name)")
    return name, nl.LAW_IDS[name]


@dataclass(eq=False)
class NonlinearSystem:
    """The nonlinear model of a train on a track at one speed, ready for integration.

    Parameters
    ----------
    train : Train
    track : Track
    speed : float
        V [m/s].
    contact : {"table", "joly"}
        Contact model (:data:`CONTACT_MODELS`).
    creep_law : str or callable
        A name of :data:`raildyn.contact.creep.CREEP_LAWS` (or the law itself), ``"none"``
        (no tangential forces, for energy checks); default from the train's ``[nonlinear] creep_law``.
    rear_position : float
        s of the rear coupling E_1 at t = 0 [m].
    irregularities : Irregularities, optional
        Track irregularities (:class:`raildyn.track.irregularities.Irregularities`) under
        every running gear at its own position (:mod:`raildyn.simulation.excitation`); None,
        or all channels zero: the perfect track (the kernel then runs exactly as without).
    """

    train: Train
    track: Track
    speed: float
    contact: str = "table"
    creep_law: object = None
    rear_position: float = 0.0
    jacobian_band_stations: int = 3
    irregularities: object = None
    arrays: dict = field(default_factory=dict, repr=False)
    #: what the integrator checks after every output point (:mod:`raildyn.simulation.events`)
    stop_events: tuple = (CONTACT_CHECKS,)

    def __post_init__(self):
        tr = self.train
        if not isinstance(tr, Train):
            raise InputError("train", f"got {type(tr).__name__}; the simulation needs a train "
                             "description (a rig has no track frames)")
        if self.contact not in CONTACT_MODELS:
            raise InputError("contact", f"got {self.contact!r}; expected one of "
                             f"{', '.join(CONTACT_MODELS)}")
        if not (isinstance(self.jacobian_band_stations, (int, np.integer))
                and self.jacobian_band_stations >= 0):
            raise InputError("jacobian_band_stations", f"got {self.jacobian_band_stations!r}; "
                             "expected an integer >= 0 (stations on each side of the band)")
        n = tr.n_rodales
        if n < 3:
            raise InputError("train.composition", "the nonlinear model needs at least 2 cars "
                             "(3 running gears) for the end-rodal guidance")
        self.model = assemble(tr)
        self.coords = TrainCoordinates(n)
        nd = self.coords.ndof
        nlp = tr.nonlinear
        if nlp.creep_laws and self.creep_law is None:
            key = nlp.creep_laws[0][0]
            raise InputError(f'nonlinear.creep_laws."{key}"', "creep laws for some wheels run "
                             "on the topology kernel only: simulate with kernel='topology' "
                             "(raildyn simulate --kernel topology), or give one creep_law "
                             "for every wheel", tr.source)
        self.creep_law_name, law = _law(nlp.creep_law if self.creep_law is None
                                        else self.creep_law)
        self.law = law
        mu = self.track.friction if self.track.friction is not None else nlp.friction
        self.friction = float(mu)
        lengths = np.array([car.length for car in tr.cars])
        self.lengths = lengths
        from ..track.kinematics import coupling_offsets
        self.s0 = coupling_offsets(lengths, rear=self.rear_position)

        c = tr.contact
        geo = self.model.geometry
        E = nlp.young_modulus
        Estar = E / (2.0 * (1.0 - nlp.poisson_ratio ** 2))
        fp = np.zeros(len(nl.FP))
        F = nl._F
        fp[F["speed"]] = self.speed
        fp[F["gravity"]] = tr.options.gravity
        fp[F["r0"]] = c.r0
        fp[F["e0"]] = c.e0
        fp[F["combined_modulus"]] = Estar
        fp[F["shear_modulus"]] = nlp.shear_modulus
        fp[F["poisson"]] = nlp.poisson_ratio
        fp[F["mu"]] = self.friction
        fp[F["correction"]] = nlp.kalker_correction
        fp[F["kappa"]] = geo.roll_slope
        fp[F["w_uu"]] = geo.w_uu
        fp[F["w_psipsi"]] = geo.w_psipsi
        fp[F["gamma_slope"]] = geo.gamma_slope
        fp[F["conicity"]] = geo.equivalent_conicity
        fp[F["gamma0"]] = c.gamma0
        for key in ("f11", "f22", "f23", "f33"):
            fp[F[key]] = getattr(c, key)
        ic = tr.intercar
        fp[F["kpsi"]], fp[F["dpsi"]] = ic.yaw_stiffness, ic.yaw_damping
        fp[F["kphi"]], fp[F["dphi"]] = ic.roll_stiffness, ic.roll_damping
        fp[F["dpitch"]] = ic.pitch_damping
        ld = ic.longitudinal_dampers
        ld_v = np.array([0.0, 1.0])
        ld_f = np.array([0.0, 1.0])
        if ld is not None:
            fp[F["ld_ks"]], fp[F["ld_d"]] = ld.series_stiffness, ld.lateral_offset
            ld_v, ld_f = np.array(ld.velocities), np.array(ld.forces)
            if np.any(np.diff(ld_f) <= 0):
                raise InputError("intercar_types.longitudinal_dampers.forces",
                                 "the nonlinear simulation integrates the damper stroke from "
                                 "its force, so the curve's forces must increase strictly")
        pert = self.track.perturbation
        has_kink = pert is not None and pert.kind == "kink"
        if has_kink:
            fp[F["kink_amp"]], fp[F["kink_pos"]], fp[F["kink_len"]] = (
                pert.amplitude, pert.position, pert.length)

        # internal states: Nishimura (2 per rodal), longitudinal dampers (1 per inner joint)
        air = 1 if nlp.air_spring_model == "nishimura" else 0
        n_nish = 2 * n if air else 0
        n_ld = (n - 2) if ld is not None else 0
        ns = n_nish + n_ld
        ip = np.zeros(len(nl.IP), dtype=np.int64)
        I = nl._I
        ip[I["n"]] = n
        ip[I["keep_roll"]] = int(tr.options.rodal_roll_in_suspension)
        ip[I["contact_mode"]] = 0 if self.contact == "table" else 1
        ip[I["air_model"]] = air
        ip[I["has_ld"]] = int(ld is not None)
        ip[I["solid"]] = int(tr.running_gears[0].wheels == "solid")
        ip[I["has_kink"]] = int(has_kink)
        ip[I["base_nish"]] = 0
        ip[I["base_ld"]] = n_nish
        ip[I["n_internal"]] = ns
        ip[I["gravity_roll"]] = int(tr.options.carbody_gravity_roll)

        cars = np.array([[car.length, car.cg_height, car.mass, car.roll_inertia,
                          car.pitch_inertia, car.yaw_inertia] for car in tr.cars])
        rods = np.zeros((n, 15))
        for j in range(n):
            gear, s = tr.running_gears[j], tr.suspensions[j]
            rods[j, :11] = [gear.mass, gear.roll_inertia, gear.yaw_inertia,
                            gear.wheel_spin_inertia, tr.supported_car[j], s.height,
                            s.semi_spacing, s.lateral_stiffness, s.lateral_damping,
                            s.vertical_stiffness, s.vertical_damping]
            if air:
                ni = s.nishimura
                rods[j, 11:15] = [ni.k1, ni.k2, ni.k3, ni.c]
        G = guidance_rows(self.coords, lengths)
        gstart = np.zeros(n, dtype=np.int64)
        gcoef = np.zeros((n, 3))
        for j in range(n):
            nz = np.flatnonzero(np.abs(G[j]) > 0)
            g0 = min(int(nz.min()), n - 3)
            gstart[j] = g0
            gcoef[j] = G[j, g0:g0 + 3]
            assert np.allclose(G[j, :g0], 0) and np.allclose(G[j, g0 + 3:], 0)
        ends = np.zeros((2, 5))
        for e, end in enumerate((tr.rear_end, tr.front_end)):
            if end.condition == "restrained":
                ends[e] = [end.lateral_stiffness, end.lateral_damping, end.yaw_stiffness,
                           end.yaw_damping, 1.0]

        # constant mass matrix: the linear model's, without the rodal roll κ² term
        M0 = np.array(self.model.M, dtype=float)
        for j in range(n):
            iu = self.coords.u(j)
            M0[iu, iu] -= tr.running_gears[j].roll_inertia * geo.roll_slope ** 2

        # station ordering of the coordinates
        station_q = []
        for j in range(n):
            idx = [self.coords.y(j), self.coords.z(j)]
            if j < n - 1:
                idx.append(self.coords.phi(j))
            idx.append(self.coords.u(j))
            station_q.append(idx)
        # order of the mass-matrix solve: the lateral coordinates (y, φ, u) station by
        # station, then the vertical z: M has no z–lateral coupling, so that this block-diagonal
        # order narrows the band (2 stations × 3 instead of × 4) of the Cholesky factorisation
        # done at every right-hand-side call, and the z block is tridiagonal
        vertical = [self.coords.z(j) for j in range(n)]
        perm = np.array([i for st in station_q for i in st if i not in vertical] + vertical,
                        dtype=np.int64)
        inv = np.empty(nd, dtype=np.int64)
        inv[perm] = np.arange(nd)
        Mp = M0[np.ix_(perm, perm)]
        rows, cols = np.nonzero(np.abs(Mp) > 0)
        bw = int(np.max(np.abs(rows - cols)))
        mband = np.zeros((nd, bw + 1))
        for i in range(nd):
            for k in range(bw + 1):
                if i - k >= 0:
                    mband[i, k] = Mp[i, i - k]
        station_s = [[] for _ in range(n)]
        for j in range(n_nish // 2):
            station_s[j] += [2 * j, 2 * j + 1]
        for jj in range(n_ld):
            station_s[jj + 1].append(n_nish + jj)
        pos_q = np.zeros(nd, dtype=np.int64)
        pos_v = np.zeros(nd, dtype=np.int64)
        pos_s = np.zeros(max(ns, 1), dtype=np.int64)
        p = 0
        station_start = []
        for j in range(n):
            station_start.append(p)
            for i in station_q[j]:
                pos_q[i] = p
                p += 1
            for i in station_q[j]:
                pos_v[i] = p
                p += 1
            for i in station_s[j]:
                pos_s[i] = p
                p += 1
        self.n_states = p
        self.n_internal = ns
        size = max(np.diff(station_start + [p]))
        self.half_band = int(min(p - 1, (self.jacobian_band_stations + 1) * size))

        tab_x0, tab_dx, tab_c = 0.0, 1.0, np.zeros((4, 1, nl.N_TABLE_COLUMNS))
        self.table = None
        if self.contact == "table":
            self.table = contact_table_for(tr, self.track)
            tab_x0, tab_dx, tab_c = kernel_table(self.table)
            fp[F["u_max"]] = float(self.table.u[-1])
            # a solid axle spins at V/r_c, r_c the rolling radius of the centred wheelset
            r_c = 0.5 * (self.table(0.0, "rolling_radius_left")
                         + self.table(0.0, "rolling_radius_right"))
            fp[F["spin_radius"]] = float(r_c)
        else:
            fp[F["u_max"]] = math.inf
            fp[F["spin_radius"]] = c.r0
        al = build_alignment(self.track)
        self.alignment = al
        ka = al.kernel_arrays()
        track_arrays = tuple(np.ascontiguousarray(a, dtype=float) for a in ka[:6]) + (
            np.array([ka[6]]),)
        # irregularities: the rails' splines ride in the track tuple (both CVODE backends
        # and the output step read the same arrays), the grid in fp, the switch in ip
        irr_c = np.zeros((4, 1, nl.N_RAIL_COLUMNS))
        if self.irregularities is not None:
            from .excitation import check_coverage, is_zero, rail_spline
            x0_irr, dx_irr, coeffs = rail_spline(self.irregularities)
            check_coverage(self.irregularities, float(self.s0[0]), float(self.s0[-1]))
            if not is_zero(self.irregularities):
                irr_c = coeffs
                fp[F["irr_x0"]], fp[F["irr_dx"]] = x0_irr, dx_irr
                ip[I["has_irr"]] = 1
        track_arrays = track_arrays + (irr_c,)
        width = max(nd, ns + 1, nl.N_TABLE_COLUMNS, 32, bw + 1)
        self.arrays = dict(
            fp=fp, ip=ip, cars=cars, rods=rods, gstart=gstart, gcoef=gcoef, ends=ends,
            ld_v=ld_v, ld_f=ld_f, s0=self.s0.astype(float), track_arrays=track_arrays,
            tab_x0=float(tab_x0), tab_dx=float(tab_dx),
            tab_c=np.ascontiguousarray(tab_c), mband0=mband, bw=bw,
            perm=np.concatenate([perm, inv]), pos_q=pos_q, pos_v=pos_v, pos_s=pos_s)
        self._work = np.zeros((nl.N_WORK_ROWS_EXTRA + nd, max(width, 2 * n)))
        self._diag_w = np.zeros((n, 2, len(nl.DIAG_WHEEL)))
        self._diag_r = np.zeros((n, len(nl.DIAG_RODAL)))
        self._xdot_out = np.zeros(p)
        self.station_start = np.array(station_start)
        # data of the coloured Jacobian (nonlinear.jac_core)
        q_station = np.zeros(nd, dtype=np.int64)
        for j, idx in enumerate(station_q):
            q_station[idx] = j
        s_station = np.zeros(max(ns, 1), dtype=np.int64)
        for j, idx in enumerate(station_s):
            s_station[idx] = j
        kind = np.zeros(p, dtype=np.int64)
        index = np.zeros(p, dtype=np.int64)
        kind[pos_q], index[pos_q] = 0, np.arange(nd)
        kind[pos_v], index[pos_v] = 1, np.arange(nd)
        if ns:
            kind[pos_s[:ns]], index[pos_s[:ns]] = 2, np.arange(ns)
        typ = np.full(p, 1e-3)           # position scale of the difference steps [m, rad]
        typ[pos_v] = 1e-2                 # velocity scale [m/s, rad/s]
        self._jac_data = dict(
            typ=typ, st_start=np.array(station_start + [p], dtype=np.int64),
            q_station=q_station, s_station=s_station, state_kind=kind, state_index=index,
            reach=2, jw=np.zeros((6, max(p, nd))), xp=np.zeros(p))
        self.nadal_angle = (float(max(self.table.data["contact_angle_left"].max(),
                                      self.table.data["contact_angle_right"].max()))
                            if self.table is not None else math.radians(70.0))

    # -- kernel calls -----------------------------------------------------------------------
    def _call(self, t, x, xdot, want, static):
        a = self.arrays
        return nl.rhs_core(float(t), x, a["fp"], a["ip"], a["cars"], a["rods"], a["gstart"],
                           a["gcoef"], a["ends"], a["ld_v"], a["ld_f"], a["s0"],
                           a["track_arrays"], a["tab_x0"], a["tab_dx"],
                           a["tab_c"], a["mband0"], a["bw"], a["perm"], a["pos_q"], a["pos_v"],
                           a["pos_s"], self.law, xdot, self._work, self._diag_w, self._diag_r,
                           want, static)

    def jac(self, t, x, xdot, J):
        """Fill the band (``half_band``) of ``J`` with ∂ẋ/∂x at (t, x) (CVODE ``jacfn``
        signature; ``xdot`` is not used): the coloured finite-difference Jacobian of
        :func:`raildyn.simulation.nonlinear.jac_core`, in one compiled call."""
        a = self.arrays
        d = self._jac_data
        nl.jac_core(float(t), x, a["fp"], a["ip"], a["cars"], a["rods"], a["gstart"],
                    a["gcoef"], a["ends"], a["ld_v"], a["ld_f"], a["s0"], a["track_arrays"],
                    a["tab_x0"], a["tab_dx"], a["tab_c"], a["mband0"], a["bw"], a["perm"],
                    a["pos_q"], a["pos_v"], a["pos_s"], self.law, self._work, self._diag_w,
                    self._diag_r, J, self.half_band, d["typ"], d["st_start"], d["q_station"],
                    d["s_station"], d["state_kind"], d["state_index"], d["reach"], d["jw"],
                    d["xp"], -1)

    def rhs(self, t, x, xdot):
        """Fill ``xdot`` with dx/dt at (t, x) (CVODE signature)."""
        self._call(t, x, xdot, 0, False)

    def fun(self, t, x):
        """dx/dt at (t, x) as a new array (solve_ivp signature)."""
        out = np.empty(self.n_states)
        self._call(t, np.ascontiguousarray(x, dtype=float), out, 0, False)
        return out

    def static_residual(self, t, qs):
        """Generalised forces at zero velocity and internal-state rates, for q and s in ``qs``."""
        x = self.pack(qs[:self.coords.ndof], np.zeros(self.coords.ndof), qs[self.coords.ndof:])
        out = np.zeros(self.n_states)
        self._call(t, x, out, 0, True)
        a = self.arrays
        return np.concatenate([out[a["pos_q"]], out[a["pos_s"][:self.n_internal]]])

    def diagnostics(self, t, x):
        """Accelerations and contact quantities at (t, x): (xdot, wheel (n,2,k), rodal (n,k), lifts)."""
        xdot = np.zeros(self.n_states)
        self._call(t, x, xdot, 1, False)
        lifts = self._call(t, x, xdot, -1, False)
        return xdot, self._diag_w.copy(), self._diag_r.copy(), lifts

    def record(self, t, x, k, X, XD, W, R):
        """Store the output point (t, x) in row ``k`` of the state, rate, wheel and rodal
        arrays (what :meth:`diagnostics` returns, in one compiled call); returns the number
        of wheels with a negative normal force."""
        a = self.arrays
        return nl.record_core(float(t), x, a["fp"], a["ip"], a["cars"], a["rods"], a["gstart"],
                              a["gcoef"], a["ends"], a["ld_v"], a["ld_f"], a["s0"],
                              a["track_arrays"], a["tab_x0"], a["tab_dx"], a["tab_c"],
                              a["mband0"], a["bw"], a["perm"], a["pos_q"], a["pos_v"],
                              a["pos_s"], self.law, self._xdot_out, self._work, self._diag_w,
                              self._diag_r, int(k), X, XD, W, R)

    @property
    def has_irregularities(self) -> bool:
        """True when the kernel runs with track irregularities (given and not all zero)."""
        return bool(self.arrays["ip"][nl._I["has_irr"]])

    def with_curves_scaled(self, factor: float) -> "NonlinearSystem":
        """A copy running on the same circuit with its curvature, heading and cross level
        scaled by ``factor`` (a homotopy of the track: 0 straight, 1 the circuit itself; the
        cant angle asin(λc/2e0) follows). The copy has its own kernel arrays and work buffers;
        ``self`` is left as it is. Used by
        :func:`raildyn.simulation.equilibrium.curving_equilibrium`."""
        import copy
        if not (isinstance(factor, (int, float)) and math.isfinite(factor)):
            raise InputError("factor", f"got {factor!r}; expected a finite number")
        new = copy.copy(self)
        ta = self.arrays["track_arrays"]
        new.arrays = dict(self.arrays)
        new.arrays["track_arrays"] = (ta[0],) + tuple(
            np.ascontiguousarray(a * float(factor)) for a in ta[1:6]) + tuple(ta[6:])
        new._work = np.zeros_like(self._work)
        new._diag_w = np.zeros_like(self._diag_w)
        new._diag_r = np.zeros_like(self._diag_r)
        new._xdot_out = np.zeros_like(self._xdot_out)
        new._jac_data = dict(self._jac_data, jw=np.zeros_like(self._jac_data["jw"]),
                             xp=np.zeros_like(self._jac_data["xp"]))
        return new

    # -- state layout ----------------------------------------------------------------------
    def pack(self, q, v, s=None):
        a = self.arrays
        x = np.zeros(self.n_states)
        x[a["pos_q"]] = q
        x[a["pos_v"]] = v
        if self.n_internal:
            x[a["pos_s"][:self.n_internal]] = s if s is not None else 0.0
        return x

    def unpack(self, x):
        """(q, v, s) from a state vector (or a stack of them, last axis the state)."""
        a = self.arrays
        x = np.asarray(x)
        return (x[..., a["pos_q"]], x[..., a["pos_v"]],
                x[..., a["pos_s"][:self.n_internal]])

    @property
    def ndof(self) -> int:
        return self.coords.ndof

    def mass_matrix(self, q):
        """Full mass matrix M(q) [kg…] in the model's coordinate order (for checks)."""
        M = np.array(self.model.M, dtype=float)
        tr = self.train
        geo = self.model.geometry
        for j in range(tr.n_rodales):
            iu = self.coords.u(j)
            gear = tr.running_gears[j]
            M[iu, iu] -= gear.roll_inertia * geo.roll_slope ** 2
            if self.table is not None:
                _, _, w1, th1 = self.table.constraint(np.clip(q[iu], self.table.u[0],
                                                              self.table.u[-1]))
            else:
                w1, th1 = geo.w_uu * q[iu], geo.roll_slope
            M[iu, iu] += gear.mass * float(w1) ** 2 + gear.roll_inertia * float(th1) ** 2
        return M

    def mechanical_energy(self, x) -> float:
        """Kinetic + elastic + gravitational energy on straight track [J] (linear air springs,
        rotational inter-car springs; for the energy-conservation check)."""
        tr = self.train
        if tr.nonlinear.air_spring_model != "linear" or self.n_internal:
            raise InputError("train", "mechanical_energy covers linear air springs and "
                             "rotational inter-car springs only")
        q, v, _ = self.unpack(x)
        c = self.coords
        n = tr.n_rodales
        g = tr.options.gravity
        geo = self.model.geometry
        E = 0.5 * v @ self.mass_matrix(q) @ v
        for k, car in enumerate(tr.cars):
            E += car.mass * g * 0.5 * (q[c.z(k)] + q[c.z(k + 1)])
            if tr.options.carbody_gravity_roll:     # centre of mass h cos φ above the line
                E += car.mass * g * car.cg_height * math.cos(q[c.phi(k)])
        kr = float(tr.options.rodal_roll_in_suspension)
        for j in range(n):
            u = q[c.u(j)]
            if self.table is not None:
                w, th, _, _ = (float(a) for a in self.table.constraint(u))
            else:
                psi = guidance_rows(c, self.lengths)[j] @ q
                w = 0.5 * geo.w_uu * u * u + 0.5 * geo.w_psipsi * psi * psi
                th = geo.roll_slope * u
            s, k = tr.suspensions[j], tr.supported_car[j]
            E += tr.running_gears[j].mass * g * w
            dl = q[c.y(j)] - s.height * q[c.phi(k)] - u + kr * s.height * th
            dz = q[c.z(j)] - w
            dr = q[c.phi(k)] - kr * th
            E += s.lateral_stiffness * dl ** 2 + s.vertical_stiffness * dz ** 2 \
                + s.semi_spacing ** 2 * s.vertical_stiffness * dr ** 2
        ic = tr.intercar
        for j in range(1, n - 1):
            a0, a1 = self.lengths[j - 1], self.lengths[j]
            db = (q[j + 1] - q[j]) / a1 - (q[j] - q[j - 1]) / a0
            dph = q[c.phi(j)] - q[c.phi(j - 1)]
            E += 0.5 * ic.yaw_stiffness * db ** 2 + 0.5 * ic.roll_stiffness * dph ** 2
        for e, (end, jy, k) in enumerate(((tr.rear_end, 0, 0), (tr.front_end, n - 1, n - 2))):
            if end.condition == "restrained":
                be = (q[k + 1] - q[k]) / self.lengths[k]
                E += 0.5 * end.lateral_stiffness * q[jy] ** 2 + 0.5 * end.yaw_stiffness * be ** 2
        return float(E)
