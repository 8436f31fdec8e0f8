"""Vehicle builders: a validated description → a :class:`~raildyn.model.topology.Topology` →
the linear :class:`~raildyn.model.linear_model.Model` (``docs/architecture.md``).

Every builder ends in :func:`model_from_topology`, which eliminates the constraints, makes the
bodies' elements, finds the static wheel loads and builds the connections' elements from the
element registry (:mod:`raildyn.model.kinds`). Vehicle kinds: :mod:`.talgo` (the thesis's
articulated set of single-axle running gears), :mod:`.bogie` (a car on two bogies),
:mod:`.jakobs` (a Jakobs-bogie set), put together with couplers by :mod:`.consist`
(``docs/vehicles.md``).
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from ...errors import ModelError
from ..elements import Element
from ..kinds import BuildContext, build_elements, check_params
from ..linear_model import Model, finish_model
from ..topology import (BODY_DOFS, TRACK, Connection, Coordinate, Marker, Reduction, Topology,
                        eliminate)

__all__ = ["body_elements", "static_deflection", "static_wheel_loads", "model_from_topology",
           "hold_wheels"]

_DEFAULT_LOCAL = ("lateral", "vertical", "roll", "pitch", "yaw")
_DEFAULT_MOTION = ("lateral", "bounce", "roll", "pitch", "yaw")


def body_elements(red: Reduction, extra_stiffness: dict | None = None) -> list[Element]:
    """One body element per body: its degrees of freedom that move with q (a degree of freedom
    the track prescribes has a zero row in T: its inertia force goes into the rail), mass
    diag(m, m, Ix, Iy, Iz), the gyroscopic coupling of its spinning wheels, and its track-input
    map (T_r rows)."""
    out = []
    extra_stiffness = extra_stiffness or {}
    for b in red.topology.bodies:
        dofs = [d for d in BODY_DOFS if d in b.dofs and red.moves(b.name, d)]
        if not dofs:
            raise ModelError(f"body {b.name!r} does not move with any independent coordinate")
        Tq, Tr = red.rows(b.name, dofs)
        mass_of = {"y": b.mass, "z": b.mass, "roll": b.inertia[0], "pitch": b.inertia[1],
                   "yaw": b.inertia[2]}
        names = dict(zip(BODY_DOFS, b.local_names or _DEFAULT_LOCAL))
        cats = dict(zip(BODY_DOFS, b.categories or
                        tuple(f"{b.kind} {m}" for m in _DEFAULT_MOTION)))
        gyro = None
        if b.spin_inertia > 0.0 and "roll" in dofs and "yaw" in dofs:
            # spinning wheels (angular momentum Iy V/r0 along y): −Iy (V/r0) ψ̇ in the roll
            # equation, +Iy (V/r0) φ̇ in the yaw equation
            gyro = np.zeros((len(dofs), len(dofs)))
            i, k = dofs.index("roll"), dofs.index("yaw")
            gyro[i, k] = -b.spin_inertia / b.wheel_radius
            gyro[k, i] = b.spin_inertia / b.wheel_radius
        out.append(Element(
            name=b.name, kind="body", J=Tq, local=tuple(names[d] for d in dofs),
            local_units=tuple("m" if d in ("y", "z") else "rad" for d in dofs),
            categories=tuple(cats[d] for d in dofs),
            mass=np.diag([mass_of[d] for d in dofs]), damping_times_speed=gyro,
            stiffness=extra_stiffness.get(b.name), index=_body_index(b),
            E=Tr if Tr.any() else None))
    return out


def _body_index(b) -> int:
    tail = b.name.rsplit(" ", 1)[-1]
    return int(tail) - 1 if tail.isdigit() else 0


def static_deflection(red: Reduction, elements, gravity: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """The coordinates q where ``elements``' stiffness balances the bodies' weights (contact
    left out), and the weights F_b on the bodies' degrees of freedom [N].

    Only the vertical plane is solved (coordinates that move some body vertically or in
    pitch: lateral and vertical decouple on straight track, which keeps the lateral elements
    out); series (Maxwell) elements carry no static force, their dampers relax. Each element
    adds its own few columns to a sparse K (linear in the train's size)."""
    n = red.T.shape[1]
    vert = [i for (b, d), i in red.index.items() if d in ("z", "pitch")]
    ptr = red.T.indptr                              # the coordinates they move with:
    sel = np.unique(np.concatenate([red.T.indices[ptr[i]:ptr[i + 1]] for i in vert]
                                   + [np.zeros(0, dtype=red.T.indices.dtype)]))
    # K over the coordinates ``sel`` only: every element's block, its entries outside sel
    # dropped (lateral elements drop out whole)
    local = np.full(n, -1, dtype=np.int64)
    local[sel] = np.arange(sel.size)
    rows, cols, vals = [], [], []
    for e in elements:
        if e.stiffness is not None and e.mass is None and e.kind != "contact":
            c, block = e.project_compact(e.stiffness)
            lc = local[c]
            rows.append(np.repeat(lc, c.size))
            cols.append(np.tile(lc, c.size))
            vals.append(block.ravel())
    rows, cols, vals = (np.concatenate(a) if a else np.zeros(0) for a in (rows, cols, vals))
    keep = (rows >= 0) & (cols >= 0)
    K = scipy.sparse.csc_matrix((vals[keep], (rows[keep], cols[keep])),
                                shape=(sel.size, sel.size))
    F_b = np.zeros(red.T.shape[0])
    for b in red.topology.bodies:
        i = red.index.get((b.name, "z"))
        if i is not None:
            F_b[i] = -b.mass * gravity
    q = np.zeros(n)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", scipy.sparse.linalg.MatrixRankWarning)
            q[sel] = scipy.sparse.linalg.spsolve(K, (red.T.T @ F_b)[sel])
    except (RuntimeError, scipy.sparse.linalg.MatrixRankWarning):
        q[sel] = np.nan
    if not np.all(np.isfinite(q)):
        raise ModelError("the suspension does not hold every body up: its vertical stiffness "
                         "is singular (a body without vertical support)")
    return q, F_b


def static_wheel_loads(red: Reduction, elements, gravity: float) -> np.ndarray:
    """Static vertical load on each station's wheels [N], the rails' reactions to gravity.

    The bodies' weights act on their vertical degrees of freedom; the independent coordinates
    settle where the suspension balances them (K q = Tᵀ F_g, contact left out; series
    spring–dampers carry no static force), and the load
    under station j is the generalised force conjugate to the level input there,
    ``∂Π/∂r_level,j = Σ_e E_eᵀ k_e J_e q + Σ_bodies m g T_r[z, level_j]`` (Π the potential
    energy; the rail holding a body up does the work of its level's displacement).
    """
    nr = red.T_r.shape[1]
    q, F_b = static_deflection(red, elements, gravity)
    dPi = -(red.T_r.T @ F_b)
    for e in elements:
        if e.stiffness is not None and e.mass is None and e.E is not None:
            dPi += e.E.T @ (e.stiffness @ (e.J @ q))
    loads = dPi[1::3].copy()
    if np.any(loads <= 0.0):
        bad = int(np.argmin(loads))
        raise ModelError(f"running gear {bad + 1} carries {loads[bad]:.4g} N statically; every "
                         "running gear must carry a load (check the suspension and masses)")
    assert loads.shape == (nr // 3,)
    return loads


def model_from_topology(description, topology: Topology, *, contact, geometry,
                        solid: tuple[bool, ...], gravity: float | None, notes=(),
                        extra_stiffness: dict | None = None,
                        element_order=None, loads=None, is_rig: bool = False) -> Model:
    """The linear model of a topology (the last step of every builder).

    ``element_order(bodies, connections)`` may interleave body and connection elements
    (the Talgo builder keeps the order of the thesis's assembly); by default bodies first.
    ``loads`` [N] per station replaces the static solution where the description prescribes
    them (the rig's axle load)."""
    red = eliminate(topology, contact.e0)
    bodies = body_elements(red, extra_stiffness)
    # the contact elements need the static loads, which need the other elements: build
    # those first, then the contacts, and put every connection's elements back in order
    built = {}
    ctx0 = BuildContext(red, contact, geometry, None, solid)
    for i, c in enumerate(topology.connections):
        if c.kind != "wheel_rail_contact":
            built[i] = build_elements([c], ctx0)
    # couplers are assembled unstrained between vehicles standing on their own suspension:
    # they carry no weight (the consist's load distribution is each vehicle's own)
    carrying = [e for i, v in built.items() if topology.connections[i].kind != "coupler"
                for e in v]
    loads = (np.asarray(loads, float) if loads is not None
             else static_wheel_loads(red, bodies + carrying, gravity))
    ctx = BuildContext(red, contact, geometry, loads, solid)
    for i, c in enumerate(topology.connections):
        if i not in built:
            built[i] = build_elements([c], ctx)
    conns = [e for i in range(len(topology.connections)) for e in built[i]]
    elements = element_order(bodies, conns) if element_order else bodies + conns
    return finish_model(description, red.names, elements, loads, geometry, is_rig=is_rig,
                        notes=notes, reduction=red)


def hold_wheels(topology: Topology, lateral_stiffness: float, vertical_stiffness: float,
                semi_gauge: float, wheel_radius: float) -> Topology:
    """The same train with its wheels held by stiff springs instead of the rigid contact.

    Every running gear with contact constraints gets its vertical and roll back as
    independent coordinates (``"<body>.z"``, ``"<body>.roll"``); its wheel–rail contact is
    replaced by a lateral and a vertical spring at each wheel's nominal contact point
    (±e0 laterally, r0 below the axle) to the track. What is left are the suspension modes
    of the vehicle on held wheels — the case an independent multibody code can reproduce
    without a wheel–rail contact model (the peer check, ``tests/peer``).
    """
    held = {c.terms[0][0][0] for c in topology.constraints if c.kind == "contact"}
    bodies = []
    for b in topology.bodies:
        if b.name in held:
            b = replace(b, markers=b.markers + (
                Marker("left wheel", 0.0, semi_gauge, -wheel_radius),
                Marker("right wheel", 0.0, -semi_gauge, -wheel_radius)))
        bodies.append(b)
    conns = [c for c in topology.connections if c.kind != "wheel_rail_contact"]
    params = check_params("spring_damper", {"ky": lateral_stiffness, "kz": vertical_stiffness},
                          "hold_wheels")
    for b in bodies:
        if b.name in held:
            for side in ("left", "right"):
                conns.append(Connection(f"{b.name} {side} wheel held", "spring_damper", b.name,
                                        f"{side} wheel", TRACK, station=b.station,
                                        params=params))
    coords = list(topology.coordinates) + [
        Coordinate(f"{name}.{d}", (((name, d), 1.0),), "m" if d == "z" else "rad")
        for name in sorted(held) for d in ("z", "roll")]
    constraints = [c for c in topology.constraints if c.kind != "contact"]
    return Topology(tuple(bodies), tuple(conns), tuple(constraints), tuple(coords),
                    topology.n_stations)
