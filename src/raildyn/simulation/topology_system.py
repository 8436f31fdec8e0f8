"""The nonlinear model of any topology on a track, ready for integration.

:class:`TopologySystem` takes a :class:`~raildyn.model.linear_model.Model` built from a
topology (``model.reduction`` set, :func:`raildyn.model.builders.model_from_topology`), a
track and a speed, and fills the named data of :mod:`raildyn.simulation.topology_kernel`
once (nothing is allocated per right-hand-side call). It offers the interface the
integrator (:func:`raildyn.simulation.integrate.integrate`, scikit-sundae's CVODE path) and
:func:`raildyn.simulation.equilibrium.static_equilibrium` use: ``rhs``, ``jac``, ``fun``,
``static_residual``, ``diagnostics``, ``pack``/``unpack`` and the stop events it declares
(:attr:`TopologySystem.stop_events`).

State vector: ``[q, q̇, s]`` (coordinates in the model's order, their rates, the internal
states of the series elements in element order).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numba
import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from ..errors import InputError, ModelError
from ..model.builders import static_deflection
from ..model.kind_laws import LAW_IDS, LAW_STATES, law_parameters
from ..model.kinds import KINDS, LAWS, BuildContext
from ..model.topology import BODY_DOFS, FRAME, TRACK, Reduction
from ..spec.train import wheel_creep_laws
from ..track.alignment import build_alignment
from . import topology_kernel as tk
from .events import StopEvent, contact_checks, max_abs_at

__all__ = ["StopEvent", "TopologySystem"]

_DOF = {d: i for i, d in enumerate(BODY_DOFS)}

JACOBIAN_BAND = 24
"""Default upper bound of the half bandwidth (in states) of the Jacobian handed to CVODE's
direct backend (``TopologySystem.cvode_half_band``; :meth:`TopologySystem.jac`, which the
linearised analyses read, keeps the reach of the forces). There the Jacobian serves CVODE's
Newton iteration only (the error control does not use it), whose convergence it barely
changes beyond the couplings of neighbouring bodies: per 6 s of the 13-car set between power
cars on the R 1500 m curve, half bands of 44 (the reach of the forces), 24, 18 and 4 take
4 776, 4 844, 4 740 and 4 851 Newton iterations, on a 5 s straight run of the TGV-like set at
60 m/s half bands of 74 and 18 take 11 521 and 11 502; the band factorisation costs ∝ half
band² and each solve ∝ half band. The band changes the step sequence, hence the run within
the integrator's error: on the 5-car set with Nishimura springs and damper curves
(tests/validation/test_topology_kernel_vs_talgo.py) the rodales' displacements differ from
the Talgo kernel's run by 2.9 µm with the full band (28), 6.2 µm at 24, 11.7 µm at 18 (the
test allows 10 µm): 24, not 18."""


def _contact_stop(system, x, dw, dr, ev, state, dt, t):
    """The contact checks of the Talgo runs (table range, divergence, Nadal, lift-off, ΔQ/Q,
    Prud'homme) on the same diagnostics columns, the messages naming the contact body."""
    import re

    stop = contact_checks(system, x, dw, dr, ev, state, dt, t)
    if stop is None:
        return None
    names = system.contact_bodies
    kind, message = stop
    message = re.sub(r"\brodal (\d+)\b",
                     lambda m: names[int(m.group(1)) - 1] if int(m.group(1)) <= len(names)
                     else m.group(0), message)
    return kind, message


def _body_stop(system, x, dw, dr, ev, state, dt, t):
    """Any body's lateral displacement beyond the divergence limit (bodies without contact
    too: a carbody whose suspension gives way)."""
    # b at this output point: kept by the record of the same point (integrate records, then
    # checks), else computed
    rec = system._recorded_b
    b = rec[1] if rec is not None and rec[0] == t else system.body_dofs(x, t)
    iy = system._lateral_rows
    if iy.size and max_abs_at(b, iy) > 10.0 * ev.divergence_limit:
        k = int(iy[np.argmax(np.abs(b[iy]))])
        name = system._row_names[k]
        return "divergence", (f"{name}: lateral displacement {b[k] * 1e3:.1f} mm above "
                              f"{10 * ev.divergence_limit * 1e3:.0f} mm (10 × the divergence "
                              f"limit) at t = {t:.3f} s")
    return None


@dataclass(frozen=True)
class _TableSource:
    """What :func:`raildyn.simulation.system.contact_table_for` reads of a train."""

    nonlinear: object
    contact: object


def _contact_structure(red):
    """The contact bodies (body order), the rows of b their contact constraints eliminate,
    the constraint matrix A of :func:`~raildyn.model.topology.eliminate` and T′ (T without
    those rows); errors name a contact constraint the kernel cannot take."""
    contact_rows = {}
    for c in red.topology.constraints:
        if c.kind != "contact":
            continue
        bodies = {b for (b, _), _ in c.terms}
        elim = [(b, d) for (b, d), _ in c.terms if d in ("z", "roll")]
        if len(bodies) != 1 or len(elim) != 1:
            raise ModelError(f"contact constraint {c.name!r}: expected one body's z or "
                             "roll (and its lateral displacement)")
        contact_rows[elim[0]] = c.name
    ct_names = sorted({b for b, _ in contact_rows},
                      key=lambda n: [b.name for b in red.topology.bodies].index(n))
    for name in ct_names:
        for dd in ("y", "z", "roll", "yaw"):
            if (name, dd) not in red.index:
                raise ModelError(f"contact body {name!r} needs the degree of freedom {dd}")
        for dd in ("z", "roll"):
            if (name, dd) not in contact_rows:
                raise ModelError(f"contact body {name!r}: its {dd} is not given by a "
                                 "contact constraint")
    elim_rows = np.array(sorted(red.index[k] for k in contact_rows), dtype=np.int64)
    A = TopologySystem._constraint_matrix(red.topology, red.index)
    # the eliminated rows must appear in their own contact constraint only
    contact_ci = [i for i, c in enumerate(red.topology.constraints) if c.kind == "contact"]
    others = np.setdiff1d(np.arange(A.shape[0]), contact_ci)
    if elim_rows.size and np.any(A[np.ix_(others, elim_rows)] != 0.0):
        raise ModelError("a contact body's z or roll appears in another constraint or "
                         "coordinate; the topology kernel eliminates them by the contact "
                         "geometry")
    Tp = red.T.toarray()                  # the kernel's dense T′
    Tp[elim_rows] = 0.0
    return ct_names, elim_rows, A, Tp


class _Frames:
    """The frame points (positions along the train where the track frames are evaluated) and
    the frame pairs (a body's station and another station: module docstring of
    :mod:`.topology_kernel`), numbered as they are first asked for."""

    def __init__(self, bodies):
        self.bodies = bodies
        self.points: dict[float, int] = {}
        self.pairs: dict[tuple, int] = {}

    def point(self, xpos) -> int:
        key = round(float(xpos), 9)
        if key not in self.points:
            self.points[key] = len(self.points)
        return self.points[key]

    def pair(self, body_name, xm) -> int:
        """Pair of ``body_name``'s station and the station ``xm`` (−1: the same station)."""
        if abs(xm - self.bodies[body_name].x) < 1e-9:
            return -1
        key = (body_name, round(float(xm), 9))
        if key not in self.pairs:
            self.pairs[key] = len(self.pairs)
        return self.pairs[key]

    def arrays(self):
        """(pair_b, pair_m, pair_mid, pair_h, pt_x) for the kernel (adds the mid points)."""
        pair_b, pair_m, pair_mid, pair_h = [], [], [], []
        for (bname, xm), _ in sorted(self.pairs.items(), key=lambda kv: kv[1]):
            bod = self.bodies[bname]
            pair_b.append(self.point(bod.x))
            pair_m.append(self.point(xm))
            pair_mid.append(self.point(0.5 * (bod.x + xm)))
            pair_h.append(bod.height)
        pt_x = np.zeros(len(self.points))
        for key, i in self.points.items():
            pt_x[i] = key
        return (np.array(pair_b, dtype=np.int64), np.array(pair_m, dtype=np.int64),
                np.array(pair_mid, dtype=np.int64), np.array(pair_h, dtype=float), pt_x)


def _offsets(topo, bodies, frames, A, elim_rows, nb):
    """The terms of the constraint and coordinate rows over several bodies (written in the
    frame of their first body: each other body's δ) and −A⁻¹ on those rows (b_off = G o)."""
    terms_rows = [c.terms for c in topo.constraints] + [c.terms for c in topo.coordinates]
    off_rows, off_terms = [], []
    for r, terms in enumerate(terms_rows):
        ref = bodies[terms[0][0][0]].x
        tl = [(frames.pair(b, ref), _DOF[d], coef) for (b, d), coef in terms]
        tl = [t for t in tl if t[0] >= 0 and t[1] in (0, 2, 4)]
        if tl:
            off_rows.append(r)
            off_terms.append(tl)
    G = np.zeros((nb, len(off_terms)))
    if off_rows:
        E = np.zeros((A.shape[0], len(off_terms)))
        E[off_rows, np.arange(len(off_terms))] = 1.0
        G = -np.linalg.solve(A, E)
        G[np.abs(G) < 1e-14 * max(1.0, np.abs(G).max())] = 0.0
        G[elim_rows] = 0.0
    return off_terms, G


def _current_laws():
    """Drop numba's cached compilations of the kernel when they predate the compiled laws
    (:mod:`raildyn.model.kind_laws`: numba keys a cache to its own file only, so a kernel
    cached before a law module was added or changed would run the former laws); they are
    then compiled anew on their first call."""
    from ..model.kind_laws import LAW_STAMP
    if tk.law_stamp() == LAW_STAMP:
        return
    for obj in vars(tk).values():
        if isinstance(obj, numba.core.registry.CPUDispatcher) and obj._cache is not None:
            obj._cache.flush()
            if obj.overloads:           # already loaded in this process: compile them anew
                obj.recompile()


def _element_table(model, red, con, bodies, frames):
    """The kernel's element table: each connection's elements (their rows L over the body
    degrees of freedom from the kind's ``build`` on an identity reduction, the reaction-only
    rows X of ``roll = "track"`` markers, the law and its parameters), then a body's own
    stiffness as a linear element (module docstring of :mod:`.topology_kernel`)."""
    nb = len(red.index)
    rows_of = {i: key for key, i in red.index.items()}
    n_r = red.topology.n_inputs
    eye_T, zero_r = scipy.sparse.identity(nb, format="csr"), scipy.sparse.csr_matrix((nb, n_r))
    eye = Reduction(red.topology, red.index, eye_T, zero_r, red.names,
                    red.units, red.semi_gauge)
    topo_full = dataclasses.replace(red.topology, bodies=tuple(
        dataclasses.replace(b, markers=tuple(dataclasses.replace(m, roll="body")
                                             for m in b.markers)) for b in red.topology.bodies))
    eye_full = Reduction(topo_full, red.index, eye_T, zero_r, red.names,
                         red.units, red.semi_gauge)
    ctx = BuildContext(eye, con, model.geometry, None, ())
    ctx_full = BuildContext(eye_full, con, model.geometry, None, ())
    el_law, el_row, el_par, el_state, par = [], [0], [], [], []
    L_rows, X_rows, row_kind = [], [], []
    elements = []
    ns = 0
    for conn in red.topology.connections:
        kind = KINDS[conn.kind]
        if kind.law == "wheel_rail_contact":
            continue
        if kind.law not in LAW_IDS:
            raise InputError(f"{conn.path or conn.name}.kind", f"{conn.kind!r} has no "
                             "compiled law on the topology kernel")
        els = kind.kernel_elements(conn, ctx)     # (a bump stop with a clearance: no
        els_full = kind.kernel_elements(dataclasses.replace(conn), ctx_full)   # linear element)
        for e, ef in zip(els, els_full):
            el_law.append(LAW_IDS[kind.law])
            el_par.append(len(par))
            par.extend(law_parameters(e, conn.params, conn.kind))
            el_state.append(ns)
            ns += LAW_STATES[kind.law]
            for i in range(len(e.local)):
                row = []
                for col in np.flatnonzero(e.J[i]):
                    bname, dname = rows_of[col]
                    xm = _marker_x(conn, bname, bodies)
                    row.append((int(col), float(e.J[i, col]),
                                frames.pair(bname, xm) if xm is not None else -1, _DOF[dname]))
                L_rows.append(row)
                row_kind.append(conn.kind)
                extra = ef.J[i] - e.J[i]
                X_rows.append([(int(c), float(extra[c])) for c in np.flatnonzero(extra)])
            el_row.append(len(L_rows))
            elements.append((conn, e))
    # stiffness of a body on its own degrees of freedom (the model's body elements, e.g.
    # the carbody's gravitational roll stiffness −m g h of [model] carbody_gravity_roll):
    # a linear element on those degrees of freedom (linear in φ, where the Talgo kernel
    # applies m g h sin φ with the frame's specific force: equal to first order)
    for e in model.elements:
        if e.kind != "body" or e.stiffness is None or not np.any(e.stiffness):
            continue
        K = np.asarray(e.stiffness, float)
        if np.any(K - np.diag(np.diag(K))):
            raise ModelError(f"body {e.name!r}: only a diagonal stiffness of a body on its "
                             "own degrees of freedom is on the topology kernel")
        bod = bodies[e.name]
        dofs = [d for d in BODY_DOFS if d in bod.dofs and red.moves(e.name, d)]
        keep = [i for i in range(len(dofs)) if K[i, i] != 0.0]
        el_law.append(LAW_IDS["linear"])
        el_par.append(len(par))
        for i in keep:
            par.extend([K[i, i], 0.0])
            L_rows.append([(red.index[(e.name, dofs[i])], 1.0, -1, _DOF[dofs[i]])])
            row_kind.append("body")
            X_rows.append([])
        el_state.append(ns)
        el_row.append(len(L_rows))
    return dict(el_law=el_law, el_row=el_row, el_par=el_par, el_state=el_state, par=par,
                L_rows=L_rows, X_rows=X_rows, ns=ns, elements=elements, row_kind=row_kind)


def _uncoupled_static_state(model, red, gravity):
    """q of the vehicles standing on their own suspension: the vertical-plane static solution
    with the couplers and the series elements left out (a series damper carries no static
    force), the state at which the builders assemble the couplers unstrained
    (:func:`raildyn.model.builders.model_from_topology`)."""
    carrying = [e for e in model.elements if e.kind != "coupler"]
    return static_deflection(red, carrying, gravity)[0]


def _mass_band(red, Tp, body_list, ct_names):
    """The constant mass matrix T′ᵀ M_b T′, its reverse Cuthill–McKee order (with the contact
    bodies' m_var t tᵀ pattern) and its band storage in that order; the index in b of every
    body's degrees of freedom."""
    nb, nq = Tp.shape
    Mb = np.zeros(nb)
    body_dof = -np.ones((len(body_list), 5), dtype=np.int64)
    for bi, b in enumerate(body_list):
        for d in b.dofs:
            i = red.index[(b.name, d)]
            body_dof[bi, _DOF[d]] = i
            Mb[i] = {"y": b.mass, "z": b.mass, "roll": b.inertia[0],
                     "pitch": b.inertia[1], "yaw": b.inertia[2]}[d]
    M0 = Tp.T @ (Mb[:, None] * Tp)
    pattern = np.abs(M0) > 0
    for name in ct_names:
        t_row = Tp[red.index[(name, "y")]]
        nz = np.flatnonzero(t_row)
        pattern[np.ix_(nz, nz)] = True
    perm = np.asarray(scipy.sparse.csgraph.reverse_cuthill_mckee(
        scipy.sparse.csr_matrix(pattern.astype(float)), symmetric_mode=True),
        dtype=np.int64)
    iperm = np.empty(nq, dtype=np.int64)
    iperm[perm] = np.arange(nq)
    Pp = pattern[np.ix_(perm, perm)]
    r_, c_ = np.nonzero(Pp)
    bw = int(np.max(np.abs(r_ - c_))) if r_.size else 0
    Mp = M0[np.ix_(perm, perm)]
    mband = np.zeros((nq, bw + 1))
    for i in range(nq):
        for k in range(min(bw, i) + 1):
            mband[i, k] = Mp[i, i - k]
    return body_dof, M0, mband, bw, perm, iperm


def _solid_flags(desc, bodies, ct_names, solid):
    """Per contact body: solid axle (given, or the rig's ``wheels``, or the description's
    running gears, or ``body.kind == "wheelset"``)."""
    if solid is None and getattr(desc, "wheels", None) in ("solid", "independent"):
        solid = tuple(desc.wheels == "solid" for _ in ct_names)      # a rig's wheelset
    if solid is None:
        gears = getattr(desc, "running_gears", None)
        stations = [bodies[n].station for n in ct_names]
        if gears is not None and all(s is not None and s < len(gears) for s in stations):
            solid = tuple(gears[s].wheels == "solid" for s in stations)
        else:
            solid = tuple(bodies[n].kind == "wheelset" for n in ct_names)
    if len(solid) != len(ct_names):
        raise InputError("solid", f"got {len(solid)} flags for {len(ct_names)} contact "
                         "bodies")
    return solid


def _marker_x(conn, body_name, bodies):
    """Track position along the train of the marker of ``conn`` on ``body_name``."""
    bod = bodies[body_name]
    if body_name == conn.body_a and conn.marker_a:
        return bod.x + bod.marker(conn.marker_a).x
    if body_name == conn.body_b and conn.body_b not in (TRACK, FRAME) and conn.marker_b:
        return bod.x + bod.marker(conn.marker_b).x
    return None


class _Gears:
    """What the integrator reads as ``system.train``: the number of contact bodies."""

    def __init__(self, n):
        self.n_rodales = n


def _state(x) -> np.ndarray:
    """``x`` as a C-contiguous, writeable float64 array (a copy only when it is not one): the
    kernel is compiled for that array type, and a read-only one (scikit-sundae's, a user's
    view) would compile it anew."""
    return x if tk._has_type(x, "f1") else np.array(x, dtype=np.float64)


class TopologySystem:
    """The nonlinear model of a topology's train on a track at one speed.

    Parameters
    ----------
    model : Model
        Built from a topology (``model.reduction`` not None).
    track : Track
    speed : float
        V [m/s] (at t = 0 with a speed ramp).
    contact : {"table", "joly"}
        Tabulated rigid contact of the wheel and rail profiles with Hertz and a creep law, or
        Joly's geometry with Kalker's linear law (the linear model's contact).
    creep_law : str, optional
        Name of a compiled creep law or ``"none"``, for every wheel; default the description's
        ``[nonlinear] creep_law``, with ``[nonlinear.creep_laws]`` for the wheels it names
        (``wheel_creep_laws``: the law names of each contact body's left and right wheel).
    nonlinear : optional
        The ``[nonlinear]`` data (wheel profile, materials, friction); default
        ``model.description.nonlinear``.
    rear_position : float
        Track position of the train's x = 0 (its rear) at t = 0 [m].
    solid : tuple of bool, optional
        Per contact body (in body order): solid axle; default from the description's
        running gears when it has them, else ``body.kind == "wheelset"``.
    irregularities : Irregularities, optional
        Track irregularities (:class:`raildyn.track.irregularities.Irregularities`), read by
        every contact body at its own position and by the elements anchored to the track or
        rolling with it, under their stations (module docstring of
        :mod:`raildyn.simulation.topology_kernel`); they must cover the stations at t = 0.
        None, or all channels zero: the perfect track (the kernel then runs exactly as
        without). A kink (``track.perturbation.kind == "kink"``) is taken from the track.
    linear_contact : optional
        r0, e0, γ0 and Kalker's coefficients (``spec.train.LinearContact``); default
        ``model.description.contact``.
    gravity : float, optional
        g [m/s²]; default ``model.description.options.gravity``.
    jacobian_band : int, optional
        Half bandwidth (in states) of the Jacobian kept for CVODE's band solver; default the
        reach of the forces in the state ordered along the train (the coupling through M⁻¹
        beyond it decays; twice that band costs 20 % more on the 13-car set between power
        cars for the same steps), at most n_states − 1 (the whole matrix); by default the
        direct CVODE backend's Newton matrix keeps at most :data:`JACOBIAN_BAND` of it
        (``cvode_half_band``: the Newton iteration converges as fast without the farther
        couplings).
    acceleration : float
        dV/dt [m/s²] of a speed ramp V(t) = max(V0 + a t, V_min) (0: constant speed; the rig's
        deceleration runs). The speed enters the creepages, the wheels' spin, the frame loads
        and the stations' distance s = s0 + ∫V dt; the longitudinal inertia of the ramp is
        not modelled (no longitudinal degree of freedom: the rig's rollers impose V).
    speed_min : float
        V_min [m/s] of the ramp.
    joly_saturation : bool
        ``contact="joly"`` with the creep laws ``johnson-vermeulen`` and
        ``shen-hedrick-elkins``: saturate the linear Kalker forces at μN (the rig's Joly
        contact); default False, the Talgo kernel's Joly contact (linear whatever the law).
    normal_passes : {1, 2}
        2: the normal forces of each call take the accelerations of a first pass (the rig's
        convention; twice the cost); 1 (default): without them, as the Talgo kernel.
    jump_smoothing : float
        Width [m] over which the contact table's jumps are spread (default 0.1 mm, the
        trains' runs; 0: the rigid table, as the rig runs).

    A rig model (``model.is_rig``) carries its description's axle load W on its wheelset
    (``model.axle_loads``, weight included): the kernel adds W − m g as a dead vertical load
    on the wheelset (field ``body_fz``), so that the normal forces carry W and the
    gravitational stiffness is −W ∂w/∂u, as the linear rig model's.

    Notes
    -----
    State vector: the coordinates ordered along the train (by the mean position of the body
    degrees of freedom each moves), each followed by its rate, the internal states after the
    coordinates of their element (``arrays["pos_q"]``, ``["pos_v"]``, ``["pos_s"]``), so that
    the Jacobian is banded.
    """

    def __init__(self, model, track, speed, *, contact="table", creep_law=None,
                 nonlinear=None, rear_position=0.0, solid=None, irregularities=None,
                 jacobian_band=None, linear_contact=None, gravity=None, acceleration=0.0,
                 speed_min=0.5, joly_saturation=False, normal_passes=1, jump_smoothing=1e-4):
        from .system import CONTACT_MODELS, _law, contact_table_for, kernel_table
        red = getattr(model, "reduction", None)
        if red is None:
            raise InputError("model", "the topology kernel needs a model built from a topology "
                             "(model.reduction is None)")
        if contact not in CONTACT_MODELS:
            raise InputError("contact", f"got {contact!r}; expected one of "
                             f"{', '.join(CONTACT_MODELS)}")
        if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
            raise InputError("speed", f"got {speed!r}; expected a speed > 0 m/s")
        if isinstance(acceleration, bool) or not isinstance(acceleration, (int, float)) or \
                not math.isfinite(acceleration):
            raise InputError("acceleration", f"got {acceleration!r}; expected a number in "
                             "m/s^2")
        if not (isinstance(speed_min, (int, float)) and 0 < speed_min <= speed):
            raise InputError("speed_min", f"got {speed_min!r}; expected 0 < speed_min <= "
                             f"speed ({speed:g} m/s)")
        if normal_passes not in (1, 2):
            raise InputError("normal_passes", f"got {normal_passes!r}; expected 1 or 2")
        desc = model.description
        nlp = nonlinear if nonlinear is not None else getattr(desc, "nonlinear", None)
        if nlp is None:
            raise InputError("nonlinear", "the description has no [nonlinear] data (wheel "
                             "profile, materials, friction); pass nonlinear=")
        # the air springs' law is the model's (its builder writes nishimura_air_springs
        # elements when [nonlinear] air_spring_model = "nishimura"): a request for Nishimura
        # on a model built without them is refused rather than run linear
        if getattr(nlp, "air_spring_model", "linear") == "nishimura" and not any(
                c.kind == "nishimura_air_springs" for c in red.topology.connections):
            raise InputError("nonlinear.air_spring_model", "got 'nishimura' but the model has "
                             "no nishimura_air_springs elements; build it from a description "
                             "with [nonlinear] air_spring_model = 'nishimura' and "
                             "[suspensions.*.nishimura] data")
        _current_laws()
        self.model = model
        self.reduction = red
        self.track = track
        self.speed = float(speed)
        self.contact = contact
        topo = red.topology
        self.creep_law_name, self.law = _law(nlp.creep_law if creep_law is None else creep_law)
        self.friction = float(track.friction if track.friction is not None else nlp.friction)
        con = linear_contact if linear_contact is not None else getattr(desc, "contact", None)
        if con is None:
            raise InputError("linear_contact", "the description has no [contact] data (r0, "
                             "e0, γ0, Kalker's coefficients); pass linear_contact=")
        if gravity is None:
            gravity = getattr(getattr(desc, "options", None), "gravity", None)
            if gravity is None:
                raise InputError("gravity", "the description has no options.gravity; pass "
                                 "gravity= [m/s²]")
        if not (isinstance(gravity, (int, float)) and 0.0 < gravity < 100.0):
            raise InputError("gravity", f"got {gravity!r}; expected g in m/s² (0, 100)")
        self._con = con

        # --- body degrees of freedom, contact bodies -------------------------------------
        nb = len(red.index)
        nq = red.T.shape[1]
        rows_of = {i: key for key, i in red.index.items()}
        self._row_names = [f"{b} {d}" for b, d in (rows_of[i] for i in range(nb))]
        ct_names, elim_rows, A, Tp = _contact_structure(red)
        self.contact_bodies = tuple(ct_names)
        # each wheel's creep law: [nonlinear.creep_laws] over the default; an explicit
        # creep_law= sets every wheel's
        overrides = tuple(getattr(nlp, "creep_laws", ()) or ()) if creep_law is None else ()
        self.wheel_creep_laws = tuple(wheel_creep_laws(self.creep_law_name, overrides,
                                                       list(ct_names)))
        ct_law = np.array([[_law(name)[1] for name in pair] for pair in self.wheel_creep_laws],
                          dtype=np.int64).reshape(-1, 2)
        self._Tp = Tp

        # --- frame points, pairs, offsets of the multi-body constraint rows ---------------
        bodies = {b.name: b for b in topo.bodies}
        body_list = list(topo.bodies)
        frames = _Frames(bodies)
        for b in body_list:
            frames.point(b.x)
        off_terms, G = _offsets(topo, bodies, frames, A, elim_rows, nb)

        tab = _element_table(model, red, con, bodies, frames)
        el_law, el_row, el_par, el_state, par = (tab[k] for k in ("el_law", "el_row", "el_par",
                                                                 "el_state", "par"))
        L_rows, X_rows, ns = tab["L_rows"], tab["X_rows"], tab["ns"]
        # couplers: assembled unstrained at the vehicles' own static state (as the builders'
        # static loads assume), their reference deflection is their deflection there
        l_d0 = np.zeros(len(L_rows))
        if "coupler" in tab["row_kind"]:
            b_static = Tp @ _uncoupled_static_state(model, red, gravity)
            for r, (row, kind) in enumerate(zip(L_rows, tab["row_kind"])):
                if kind == "coupler":
                    l_d0[r] = sum(v * b_static[c] for c, v, _, _ in row)
        self._elements = tab["elements"]
        self.n_internal = ns
        n_el = len(el_law)

        pair_b, pair_m, pair_mid, pair_h, pt_x = frames.arrays()

        body_dof, M0, mband, bw, perm, iperm = _mass_band(red, Tp, body_list, ct_names)
        self.M0 = M0

        # --- contact ---------------------------------------------------------------------
        solid = _solid_flags(desc, bodies, ct_names, solid)
        geo = model.geometry
        self.table = None
        tab_x0, tab_dx, tab_c = 0.0, 1.0, np.zeros((4, 1, 19))
        spin_radius = con.r0
        if contact == "table":
            self.table = contact_table_for(_TableSource(nlp, con), track, jump_smoothing)
            tab_x0, tab_dx, tab_c = kernel_table(self.table)
            spin_radius = float(0.5 * (self.table(0.0, "rolling_radius_left")
                                       + self.table(0.0, "rolling_radius_right")))
        self.nadal_angle = (float(max(self.table.data["contact_angle_left"].max(),
                                      self.table.data["contact_angle_right"].max()))
                            if self.table is not None else math.radians(70.0))
        al = build_alignment(track)
        self.alignment = al
        ka = al.kernel_arrays()
        self.rear_position = float(rear_position)

        # --- state layout along the train, the Jacobian's force pattern and colours --------
        layout = self._layout(red, Tp, ct_names, bodies, body_list, L_rows, X_rows, el_row,
                              el_law, jacobian_band)
        pos_q, pos_v, pos_s, st_kind, st_index, col_ptr, col_idx, pat_ptr, pat_idx, hb = layout
        self.n_states = 2 * nq + ns
        self.arrays = dict(pos_q=pos_q, pos_v=pos_v, pos_s=pos_s)
        self.half_band = hb
        # the band of CVODE's Newton matrix on the direct backend (JACOBIAN_BAND)
        self.cvode_half_band = (min(hb, JACOBIAN_BAND) if jacobian_band is None else hb)
        n_ct = len(ct_names)
        self.train = _Gears(n_ct)
        stations = [bodies[n].x for n in ct_names]
        self.s0 = self.rear_position + np.array(stations, dtype=float)
        self._lateral_rows = np.array([red.index[(b.name, "y")] for b in body_list
                                       if (b.name, "y") in red.index], dtype=np.int64)

        def csr(rows, width):
            ptr = np.zeros(len(rows) + 1, dtype=np.int64)
            for i, r in enumerate(rows):
                ptr[i + 1] = ptr[i] + len(r)
            cols = [np.array([e[k] for r in rows for e in r],
                             dtype=np.int64 if k in (0, 2, 3) else float) for k in range(width)]
            return ptr, cols

        t_rows = [[(int(c), Tp[i, c]) for c in np.flatnonzero(Tp[i])] for i in range(nb)]
        t_ptr, (t_idx, t_val) = csr(t_rows, 2)
        t_val = t_val.astype(float)
        g_rows = [[(int(c), G[i, c]) for c in np.flatnonzero(G[i])] for i in range(nb)]
        g_ptr, (g_idx, g_val) = csr(g_rows, 2)
        or_ptr = np.zeros(len(off_terms) + 1, dtype=np.int64)
        for i, tl in enumerate(off_terms):
            or_ptr[i + 1] = or_ptr[i] + len(tl)
        or_pair = np.array([t[0] for tl in off_terms for t in tl], dtype=np.int64)
        or_dof = np.array([t[1] for tl in off_terms for t in tl], dtype=np.int64)
        or_coef = np.array([t[2] for tl in off_terms for t in tl], dtype=float)
        l_ptr = np.zeros(len(L_rows) + 1, dtype=np.int64)
        for i, r in enumerate(L_rows):
            l_ptr[i + 1] = l_ptr[i] + len(r)
        l_idx = np.array([e[0] for r in L_rows for e in r], dtype=np.int64)
        l_val = np.array([e[1] for r in L_rows for e in r], dtype=float)
        l_pair = np.array([e[2] for r in L_rows for e in r], dtype=np.int64)
        l_dof = np.array([e[3] for r in L_rows for e in r], dtype=np.int64)
        x_ptr = np.zeros(len(X_rows) + 1, dtype=np.int64)
        for i, r in enumerate(X_rows):
            x_ptr[i + 1] = x_ptr[i] + len(r)
        x_idx = np.array([e[0] for r in X_rows for e in r], dtype=np.int64)
        x_val = np.array([e[1] for r in X_rows for e in r], dtype=float)
        typ = np.full(self.n_states, 1e-3)      # difference steps' scale [m, rad]
        typ[pos_v] = 1e-2                       # [m/s, rad/s]
        max_local = max([el_row[i + 1] - el_row[i] for i in range(n_el)] + [1])
        E_young = nlp.young_modulus
        body_fz = np.zeros(len(body_list))
        if getattr(model, "is_rig", False):
            names = [b.name for b in body_list]
            for name in ct_names:
                bod = bodies[name]
                W = float(model.axle_loads[bod.station])
                body_fz[names.index(name)] = -(W - bod.mass * float(gravity))
        f = dict(
            nq=nq, nb=nb, ns=ns, n_ct=n_ct, n_el=n_el, pos_q=pos_q, pos_v=pos_v, pos_s=pos_s,
            t_ptr=t_ptr, t_idx=t_idx, t_val=t_val, g_ptr=g_ptr, g_idx=g_idx,
            g_val=g_val.astype(float), or_ptr=or_ptr, or_pair=or_pair, or_dof=or_dof,
            or_coef=or_coef, pt_x=pt_x, pair_b=np.array(pair_b, dtype=np.int64),
            pair_m=np.array(pair_m, dtype=np.int64),
            pair_mid=np.array(pair_mid, dtype=np.int64), pair_h=np.array(pair_h, dtype=float),
            s_rear=self.rear_position,
            trk_s_start=np.ascontiguousarray(ka[0], dtype=float),
            trk_kappa0=np.ascontiguousarray(ka[1], dtype=float),
            trk_dkappa=np.ascontiguousarray(ka[2], dtype=float),
            trk_cross0=np.ascontiguousarray(ka[3], dtype=float),
            trk_dcross=np.ascontiguousarray(ka[4], dtype=float),
            trk_heading0=np.ascontiguousarray(ka[5], dtype=float),
            trk_contact_distance=float(ka[6]),
            body_pt=np.array([frames.point(b.x) for b in body_list], dtype=np.int64),
            body_dof=body_dof, body_mass=np.array([b.mass for b in body_list], dtype=float),
            body_inertia=np.array([b.inertia for b in body_list], dtype=float),
            body_gyro=np.array([b.spin_inertia / b.wheel_radius if b.spin_inertia > 0 else 0.0
                                for b in body_list], dtype=float),
            ct_body=np.array([[b.name for b in body_list].index(n) for n in ct_names],
                             dtype=np.int64),
            ct_solid=np.array([int(s) for s in solid], dtype=np.int64),
            el_law=np.array(el_law, dtype=np.int64), el_row=np.array(el_row, dtype=np.int64),
            el_par=np.array(el_par, dtype=np.int64),
            el_state=np.array(el_state, dtype=np.int64), par=np.array(par + [0.0], dtype=float),
            l_ptr=l_ptr, l_idx=l_idx, l_val=l_val, l_pair=l_pair, l_dof=l_dof, l_d0=l_d0,
            x_ptr=x_ptr, x_idx=x_idx, x_val=x_val,
            mband0=mband, bw=bw, perm=perm, iperm=iperm,
            speed=self.speed, acceleration=float(acceleration), speed_min=float(speed_min),
            body_fz=body_fz, normal_passes=int(normal_passes),
            joly_saturation=int(bool(joly_saturation)), gravity=float(gravity),
            mode=0 if contact == "table" else 1, ct_law=ct_law,
            r0=float(con.r0), e0=float(con.e0),
            estar=float(E_young / (2.0 * (1.0 - nlp.poisson_ratio ** 2))),
            shear=float(nlp.shear_modulus), poisson=float(nlp.poisson_ratio), mu=self.friction,
            correction=float(nlp.kalker_correction), kappa=float(geo.roll_slope),
            w_uu=float(geo.w_uu), w_psipsi=float(geo.w_psipsi),
            gamma_slope=float(geo.gamma_slope), conicity=float(geo.equivalent_conicity),
            gamma0=float(con.gamma0), f11=float(con.f11), f22=float(con.f22),
            f23=float(con.f23), f33=float(con.f33), spin_radius=float(spin_radius),
            tab_x0=float(tab_x0), tab_dx=float(tab_dx), tab_c=np.ascontiguousarray(tab_c),
            w_q=np.zeros(nq), w_v=np.zeros(nq), w_s=np.zeros(max(ns, 1)),
            w_sdot=np.zeros(max(ns, 1)), w_Q=np.zeros(nq), w_acc=np.zeros(nq),
            w_B=np.zeros((nq, bw + 1)), w_b=np.zeros(nb), w_bd=np.zeros(nb),
            w_boffdd=np.zeros(nb), w_F=np.zeros(nb), w_Fr=np.zeros(nb),
            w_off=np.zeros(max(len(off_terms), 1)), w_offd=np.zeros(max(len(off_terms), 1)),
            w_offdd=np.zeros(max(len(off_terms), 1)),
            w_delta=np.zeros((max(len(frames.pairs), 1), 5)),
            w_deltad=np.zeros((max(len(frames.pairs), 1), 5)),
            w_deltadd=np.zeros((max(len(frames.pairs), 1), 5)),
            w_ps=np.zeros(pt_x.size), w_ang=np.zeros((6, pt_x.size)),
            w_d=np.zeros(max_local), w_dd=np.zeros(max_local), w_f=np.zeros(max_local),
            w_ct=np.zeros((max(n_ct, 1), 18)), w_gval=np.zeros(19), w_gder=np.zeros(19),
            w_wk=np.zeros(32), w_N=np.zeros((max(n_ct, 1), 2)),
            w_dT=np.zeros((max(n_ct, 1), 2)), diag_w=np.zeros((max(n_ct, 1), 2, 12)),
            diag_r=np.zeros((max(n_ct, 1), 5)), jac_typ=typ,
            w_jf0=np.zeros(self.n_states), w_jf1=np.zeros(self.n_states),
            w_jxp=np.zeros(self.n_states), half_band=int(hb), st_kind=st_kind,
            st_index=st_index, col_ptr=col_ptr, col_idx=col_idx, pat_ptr=pat_ptr,
            pat_idx=pat_idx, w_Q0=np.zeros(nq), w_S0=np.zeros(max(ns, 1)), w_a0=np.zeros(nq),
            w_vec=np.zeros(nq), w_dm=np.zeros(max(n_ct, 1)),
            jac_contact_reuse=1, w_reuse=np.zeros(1, dtype=np.int64), w_ckey=np.zeros((max(n_ct, 1), 8)),
            w_cout=np.zeros((max(n_ct, 1), 3)))
        f.update(self._track_input_fields(tab, len(L_rows), bodies, ct_names, track,
                                          irregularities))
        missing = set(tk.KernelData._fields) ^ set(f)
        assert not missing, missing
        self.data = tk.KernelData(**f)
        self._kd = tk.kernel_struct(self.data)
        self._xdot_out = np.zeros(self.n_states)
        self._recorded_b = None        # (t, b) of the last output point recorded
        self.stop_events = (
            StopEvent("contact", _contact_stop, "table range, divergence, Nadal, lift-off, "
                      "ΔQ/Q, Prud'homme of every contact body (raildyn.simulation.integrate)"),
            StopEvent("body_divergence", _body_stop, "a body's lateral displacement above 10 "
                      "× the divergence limit"))

    # -- construction helpers ------------------------------------------------------------
    def _track_input_fields(self, tab, n_rows, bodies, ct_names, track, irregularities):
        """The kernel fields of the track irregularities and the kink (LAYOUT, "track
        irregularities and kink"): the rails' splines, the stations' positions and every
        local row's track-input terms (the E, E_slope, E_rate rows of its element as its kind
        builds them, over the inputs r of the topology's stations); sets
        ``self.irregularities`` (None on a perfect track)."""
        from .excitation import check_coverage, is_zero, rail_spline
        red = self.reduction
        topo = red.topology
        n_st = topo.n_stations
        # each station's inputs are read where its running gear runs: the x of its contact
        # body (else of a body of that station)
        st_x = np.full(max(n_st, 1), np.nan)
        for name in list(ct_names) + [b.name for b in topo.bodies]:
            st = bodies[name].station
            if st is not None and 0 <= st < n_st and np.isnan(st_x[st]):
                st_x[st] = bodies[name].x
        e_rows = [[] for _ in range(n_rows)]
        row = 0
        for conn, e in tab["elements"]:
            m = len(e.local)
            if e.F is not None and np.any(e.F):
                raise ModelError(f"element {e.name!r}: a direct track-input force (F) is not "
                                 "on the topology kernel")
            if e.has_input:
                zero = np.zeros((m, topo.n_inputs))
                E = e.E if e.E is not None else zero
                Es = e.E_slope if e.E_slope is not None else zero
                Er = e.input_rate_map() if e.input_rate_map() is not None else zero
                for i in range(m):
                    for k in np.flatnonzero((E[i] != 0) | (Es[i] != 0) | (Er[i] != 0)):
                        if np.isnan(st_x[k // 3]):
                            raise ModelError(f"element {e.name!r} reads the track under "
                                             f"station {k // 3}, which no body stands at")
                        e_rows[row + i].append((int(k), float(E[i, k]), float(Es[i, k]),
                                                float(Er[i, k])))
            row += m
        st_x[np.isnan(st_x)] = 0.0         # stations no element reads and no body stands at
        e_ptr = np.zeros(n_rows + 1, dtype=np.int64)
        for i, r in enumerate(e_rows):
            e_ptr[i + 1] = e_ptr[i] + len(r)
        terms = [t for r in e_rows for t in r]
        irr_x0, irr_dx, irr_c = 0.0, 1.0, np.zeros((4, 1, 8))
        self.irregularities = None
        if irregularities is not None:
            x0_irr, dx_irr, coeffs = rail_spline(irregularities)
            xs = np.concatenate([st_x[:n_st], [bodies[n].x for n in ct_names]])
            if xs.size:
                check_coverage(irregularities, self.rear_position + float(xs.min()),
                               self.rear_position + float(xs.max()))
            if not is_zero(irregularities):
                irr_x0, irr_dx, irr_c = x0_irr, dx_irr, coeffs
                self.irregularities = irregularities
        pert = getattr(track, "perturbation", None)
        kink = pert is not None and pert.kind == "kink"
        n_ct = max(len(ct_names), 1)
        return dict(
            has_irr=int(self.irregularities is not None), irr_x0=float(irr_x0),
            irr_dx=float(irr_dx), irr_c=np.ascontiguousarray(irr_c, dtype=float),
            has_kink=int(kink), kink_amp=float(pert.amplitude) if kink else 0.0,
            kink_pos=float(pert.position) if kink else 0.0,
            kink_len=float(pert.length) if kink else 1.0, st_x=st_x,
            e_ptr=e_ptr, e_inp=np.array([t[0] for t in terms], dtype=np.int64),
            e_val=np.array([t[1] for t in terms], dtype=float),
            e_slope=np.array([t[2] for t in terms], dtype=float),
            e_rate=np.array([t[3] for t in terms], dtype=float),
            w_inp=np.zeros((3, max(topo.n_inputs, 1))), w_rail=np.zeros((n_ct, 9)),
            w_ival=np.zeros(8), w_ider=np.zeros(8), w_gvalR=np.zeros(19),
            w_gderR=np.zeros(19))

    @property
    def has_irregularities(self) -> bool:
        """True when the kernel runs with track irregularities (given and not all zero)."""
        return bool(self.data.has_irr)

    @staticmethod
    def _layout(red, Tp, ct_names, bodies, body_list, L_rows, X_rows, el_row, el_law,
                jacobian_band):
        """State order along the train, force pattern of each state, colours, half band."""
        nb, nq = Tp.shape
        rows_of = {i: key for key, i in red.index.items()}
        Teff = np.abs(Tp) > 0
        for name in ct_names:       # z, roll of a contact body follow its lateral position
            iy = red.index[(name, "y")]
            for dd in ("z", "roll"):
                Teff[red.index[(name, dd)]] = Teff[iy]
        xb = np.array([bodies[rows_of[i][0]].x for i in range(nb)])
        cnt = Teff.sum(axis=0)
        xq = (Teff * xb[:, None]).sum(axis=0) / np.maximum(cnt, 1)
        n_el = len(el_law)
        law_of = {v: k for k, v in LAW_IDS.items()}
        el_cols = []
        for k in range(n_el):
            rows = range(el_row[k], el_row[k + 1])
            el_cols.append(sorted({e[0] for r in rows for e in L_rows[r]}
                                  | {e[0] for r in rows for e in X_rows[r]}))
        Pb = np.zeros((nb, nb), dtype=bool)
        for cols in el_cols:
            Pb[np.ix_(cols, cols)] = True
        for b in body_list:
            idx = [red.index[(b.name, d)] for d in b.dofs]
            Pb[np.ix_(idx, idx)] = True
        Ti = Teff.astype(float)
        PQ = (Ti.T @ Pb.astype(float) @ Ti) > 0
        el_q = [np.flatnonzero(Teff[cols].any(axis=0)) if cols else np.array([], int)
                for cols in el_cols]
        state_el = [k for k in range(n_el) for _ in range(LAW_STATES[law_of[el_law[k]]])]
        ns = len(state_el)
        items = [(float(xq[i]), 0, i) for i in range(nq)] + [
            (float(xq[el_q[k]].mean()) if el_q[k].size else 0.0, 1, j)
            for j, k in enumerate(state_el)]
        items.sort()
        pos_q = np.zeros(nq, dtype=np.int64)
        pos_v = np.zeros(nq, dtype=np.int64)
        pos_s = np.zeros(max(ns, 1), dtype=np.int64)
        n = 2 * nq + ns
        st_kind = np.zeros(n, dtype=np.int64)
        st_index = np.zeros(n, dtype=np.int64)
        p = 0
        for _, kind, i in items:
            if kind == 0:
                pos_q[i], pos_v[i] = p, p + 1
                st_kind[p], st_index[p] = 0, i
                st_kind[p + 1], st_index[p + 1] = 1, i
                p += 2
            else:
                pos_s[i] = p
                st_kind[p], st_index[p] = 2, i
                p += 1
        # force rows (Q_0 … Q_nq−1, then the internal rates) reached by each state
        s_of_q = [[] for _ in range(nq)]
        for j, k in enumerate(state_el):
            for i in el_q[k]:
                s_of_q[i].append(nq + j)
        pattern = []
        for c in range(n):
            i = st_index[c]
            if st_kind[c] < 2:
                pattern.append(sorted(list(np.flatnonzero(PQ[:, i])) + s_of_q[i]))
            else:
                pattern.append(sorted(list(el_q[state_el[i]]) + [nq + i]))
        pat_ptr = np.zeros(n + 1, dtype=np.int64)
        for c in range(n):
            pat_ptr[c + 1] = pat_ptr[c] + len(pattern[c])
        pat_idx = np.array([r for rows in pattern for r in rows], dtype=np.int64)
        # greedy colouring: states with no force row in common share a colour
        used = []
        colour_of = np.zeros(n, dtype=np.int64)
        for c in range(n):
            rows = set(pattern[c])
            for g, u in enumerate(used):
                if not (u & rows):
                    u |= rows
                    colour_of[c] = g
                    break
            else:
                used.append(set(rows))
                colour_of[c] = len(used) - 1
        order = np.argsort(colour_of, kind="stable")
        col_ptr = np.searchsorted(colour_of[order], np.arange(len(used) + 1)).astype(np.int64)
        col_idx = order.astype(np.int64)
        row_state = np.concatenate([pos_v, pos_s[:ns]])
        reach = max([abs(int(row_state[r]) - c) for c in range(n) for r in pattern[c]] + [1])
        if jacobian_band is None:
            hb = min(n - 1, reach)
        else:
            if not (isinstance(jacobian_band, (int, np.integer)) and jacobian_band >= 1):
                raise InputError("jacobian_band", f"got {jacobian_band!r}; expected an "
                                 "integer >= 1 (states on each side of the diagonal)")
            hb = min(n - 1, int(jacobian_band))
        return (pos_q, pos_v, pos_s, st_kind, st_index, col_ptr, col_idx, pat_ptr, pat_idx,
                hb)

    @staticmethod
    def _constraint_matrix(topo, index):
        nb = len(index)
        A = np.zeros((nb, nb))
        for r, terms in enumerate([c.terms for c in topo.constraints]
                                  + [c.terms for c in topo.coordinates]):
            for key, coef in terms:
                A[r, index[key]] += coef
        return A

    # -- kernel calls --------------------------------------------------------------------
    def reset(self):
        """Forget the warm starts of the normal-force iteration (a reproducible run)."""
        self._recorded_b = None
        self.data.w_N[:] = 0.0
        self.data.w_dT[:] = 0.0

    def rhs(self, t, x, xdot):
        """Fill ``xdot`` with dx/dt at (t, x) (CVODE signature)."""
        tk.rhs(float(t), _state(x), self._kd, xdot, 0, False)

    def fun(self, t, x):
        """dx/dt at (t, x) as a new array (solve_ivp signature)."""
        out = np.empty(self.n_states)
        tk.rhs(float(t), _state(x), self._kd, out, 0, False)
        return out

    def jac(self, t, x, xdot, J):
        """∂ẋ/∂x at (t, x) into ``J`` (CVODE ``jacfn`` signature; full matrix, forward
        differences in one compiled call)."""
        tk.jacobian(float(t), _state(x), self._kd, J, -1)

    def direct_callbacks(self):
        """(rhs, jac) cfuncs of the direct CVODE backend (:mod:`.topology_direct`)."""
        from .topology_direct import callbacks
        return callbacks()

    def direct_descriptor(self, keep):
        """The descriptor the direct CVODE callbacks read (:mod:`.topology_direct`)."""
        from .topology_direct import descriptor
        return descriptor(self, keep)

    def static_residual(self, t, qs):
        """Generalised forces at zero velocity and internal-state rates, for q and s in ``qs``."""
        nq = self.ndof
        x = self.pack(qs[:nq], np.zeros(nq), qs[nq:])
        out = np.zeros(self.n_states)
        tk.rhs(float(t), x, self._kd, out, 0, True)
        a = self.arrays
        return np.concatenate([out[a["pos_q"]], out[a["pos_s"][:self.n_internal]]])

    def diagnostics(self, t, x):
        """(ẋ, wheels (n, 2, 12), contact bodies (n, 5), lift-offs) at (t, x), the normal
        forces with the accelerations (the Talgo kernel's columns)."""
        x = _state(x)
        xdot = np.zeros(self.n_states)
        lifts = tk.diagnostics_pass(float(t), x, self._kd, xdot)
        return xdot, self.data.diag_w.copy(), self.data.diag_r.copy(), lifts

    def record(self, t, x, k, X, XD, W, R):
        """Store the output point (t, x) in row ``k`` of the state, rate, wheel and
        contact-body arrays (what :meth:`diagnostics` returns, in one compiled call)."""
        n = tk.record(float(t), _state(x), self._kd,
                      self._xdot_out, int(k), X, XD, W, R)
        self._recorded_b = (float(t), self.data.w_b.copy())
        return n

    def body_dofs(self, x, t=0.0):
        """The body degrees of freedom b at (t, x) (reduction order)."""
        tk.rhs(float(t), _state(x), self._kd,
               np.zeros(self.n_states), 0, True)
        return self.data.w_b.copy()

    # -- layout --------------------------------------------------------------------------
    @property
    def ndof(self) -> int:
        return self.data.nq

    def pack(self, q, v, s=None):
        a = self.arrays
        x = np.zeros(self.n_states)
        x[a["pos_q"]] = q
        x[a["pos_v"]] = v
        if self.n_internal and s is not None:
            x[a["pos_s"][:self.n_internal]] = s
        return x

    def unpack(self, x):
        x = np.asarray(x)
        a = self.arrays
        return (x[..., a["pos_q"]], x[..., a["pos_v"]],
                x[..., a["pos_s"][:self.n_internal]])

    def mass_matrix(self, q):
        """M(q) [kg…] in the model's coordinate order (for checks)."""
        M = self.M0.copy()
        red = self.reduction
        for name in self.contact_bodies:
            b = red.topology.body(name)
            t_row = self._Tp[red.index[(name, "y")]]
            u = float(t_row @ q)
            if self.table is not None:
                _, _, w1, th1 = self.table.constraint(np.clip(u, self.table.u[0],
                                                              self.table.u[-1]))
            else:
                w1, th1 = self.model.geometry.w_uu * u, self.model.geometry.roll_slope
            M += (b.mass * float(w1) ** 2 + b.inertia[0] * float(th1) ** 2) * np.outer(t_row,
                                                                                       t_row)
        return M

    def mechanical_energy(self, x) -> float:
        """Kinetic + elastic + gravitational energy on straight track [J] (for the
        energy-conservation check; elastic energy of each element from its law,
        ``raildyn.model.kinds.Law.energy``)."""
        q, v, s = self.unpack(x)
        b = self.body_dofs(x)
        E = 0.5 * v @ self.mass_matrix(q) @ v
        red = self.reduction
        g = self.data.gravity
        for bod in red.topology.bodies:
            i = red.index.get((bod.name, "z"))
            if i is not None:
                E += bod.mass * g * b[i]
        D = self.data
        laws = {LAW_IDS[name]: L for name, L in LAWS.items()}
        for e in range(D.n_el):
            law = laws[int(D.el_law[e])]
            rows = range(D.el_row[e], D.el_row[e + 1])
            d = np.array([float(D.l_val[D.l_ptr[r]:D.l_ptr[r + 1]]
                                @ b[D.l_idx[D.l_ptr[r]:D.l_ptr[r + 1]]]) - D.l_d0[r]
                          for r in rows])
            if law.energy is None:
                raise InputError("model", f"the compiled law {law.name!r} states no elastic "
                                 "energy (mechanical_energy)")
            E += law.energy(d, D.par, int(D.el_par[e]), s, int(D.el_state[e]))
        return float(E)
