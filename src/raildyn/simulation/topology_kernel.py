"""One compiled nonlinear kernel for any topology (``docs/architecture.md``, "Topology").

The kernel reads the element table of a :class:`~raildyn.model.topology.Topology` reduced by
:func:`~raildyn.model.topology.eliminate` — bodies, force elements between markers, the
eliminated constraints — as **named data**: one :data:`KernelData` named tuple whose fields
are listed, with their meaning, in :data:`LAYOUT` (a test checks the two agree). It follows
the laws of the Talgo kernel (:mod:`raildyn.simulation.nonlinear`, whose module docstring
states them and their sources), written once per element kind.

Body degrees of freedom
-----------------------
The body degrees of freedom b (:data:`raildyn.model.topology.BODY_DOFS` of every body, the
reduction's order) are ``b = T′ q + b_off(t)``: T′ is the reduction's T without the rows of
the degrees of freedom of the contact constraints (``Constraint.kind == "contact"``: each
wheelset's or rodal's vertical z and roll φ); those are given instead by the rigid contact
functions of the contact table, ``z = Γw(u)``, ``φ = Γθ(u)``, u the body's lateral
displacement (the rows of :func:`raildyn.simulation.system.kernel_table`, evaluated as the
Talgo kernel does), with ż = Γw′ u̇, z̈ = Γw′ ü + Γw″ u̇². The contact body's mass on u is
then m(1 + Γw′²) + I_x Γθ′² (projected on q through the row t of u in T′), and its velocity
term (m Γw′Γw″ + I_x Γθ′Γθ″) u̇² is a generalised force.

Elements
--------
Every connection's element has local coordinates ``d = L b`` (``L``: the rows its kind's
``build`` returns, computed over the body degrees of freedom themselves) and its compiled law
(:mod:`raildyn.model.kind_laws`) gives the local forces f (and its internal states' rates);
the body forces are ``F = −Lᵀ f``
and the generalised forces ``Q = T′ᵀ F`` plus, for the contact bodies, ``tᵀ (Γw′ F_z + Γθ′ F_φ)``.
A coupler's deflection is measured from its deflection at the vehicles' own static state
(``l_d0``: the builders assemble couplers unstrained there, so they carry no weight, as the
linear model's static loads assume). A marker with ``roll = "track"`` does not see its body's
roll (the thesis's §5.6.2 simplification), but the element's moment still acts on the body:
on a contact body it goes into the roll row of the normal forces (the Talgo kernel's
convention), elsewhere into the track.

Wheel–rail contact
------------------
Per contact body (:func:`_contact_forces`), the wheel–rail forces of
:mod:`raildyn.simulation.wheel_rail`, which the Talgo kernel calls too: normal forces from the
vertical and roll rows of the eliminated z, φ as multipliers, creepages
(:func:`raildyn.contact.creepage.contact_creepages_nb`), Hertz ellipse, the creep law by number
(``raildyn.contact.creep.LAW_IDS``), solid axle (spin V/r_c, longitudinal creep) or
independent wheels (X = 0), solved by a Newton iteration on the two normal forces.

Track frames (curves and transitions)
-------------------------------------
Each body is measured in the track frame at its own station s_b = s_rear + x_b + V t (x_b
its position along the train, :attr:`Body.x`): y_b laterally from the track centre line
there, ψ_b from the track heading αz(s_b), φ_b from the cant αx(s_b). Re-expressing a body's
degrees of freedom in the frame at another station s_m (a marker's station
s_m = s_b + x_marker, or the reference station of a constraint) adds

    δy = Y(s_b; s_m) − (αx(s_b) − αx(s_m)) H_b,   δφ = αx(s_b) − αx(s_m),
    δψ = αz(s_b) − αz(s_m),   δz = δχ = 0,

with Y(s_b; s_m) = ∫_{s_m}^{s_b} (αz(s) − αz(s_m)) ds the lateral position of the track point
s_b in the frame at s_m (½ κ Δs² on an arc; Simpson's rule with the mid-point, exact on arcs
and clothoids) and H_b the body's reference height above the rail plane (the frames roll
about the track centre line in the rail plane). A marker at x_m then sits at
``y_b + ψ_b x_m − φ_b z_m − ½ κ x_m²`` from the track under it (the versine), and two bodies'
relative yaw and roll seen by an element gain κ Δs and Δcant. Element deflections: each
entry of L acting on body B's degree of freedom k at marker station s_m gains ``L δ_k``;
constraints and coordinates (linear in the body degrees of freedom, written for one frame)
are written in the frame of the first body of their terms, so that their rows over the
other bodies gain the same δ: with A the matrix of :func:`~raildyn.model.topology.eliminate`
and o(t) these row offsets, ``b_off = −A⁻¹ o``, with its rates and accelerations
(V d/ds, V² d²/ds²; the inertia of b̈_off is a load on the bodies). The frames' loads on every
body are the Talgo kernel's: −m a_nc laterally (a_nc = V²κ cos αx + g sin αx), gravity on the
canted track m (V²κ sin αx − g cos αx) vertically, −I_x α̈x and −I_z α̈z. Coriolis terms of the
relative motion and the product of the frame rates with small velocities are neglected, as
in the Talgo kernel. Deviations from the Talgo kernel on curves (it measures the cars in the
frames of their couplings): the car's frame loads are taken at its centre instead of as the
mean over its two couplings (equal on arcs and on clothoids to first order in the cant).

Track irregularities and kinks
------------------------------
As on the Talgo kernel (:mod:`raildyn.simulation.nonlinear`, whose module docstring states
the laws; the code shared where it is geometry): every contact body reads the rails y_L, y_R,
z_L, z_R (C² splines of :mod:`raildyn.simulation.excitation`) at its own distance, with their
rates V d/ds and accelerations V² d²/ds²; each wheel's side of the contact table is read at
its displacement relative to its own rail, the rails' heights lift and roll the body, the
cross level rolls the rail cross-section
(:func:`raildyn.simulation.nonlinear.irregular_contact_geometry`), so that the body's z, roll
and their rates follow the rails (ẅ = Γw′ ü + a_w, θ̈ = Γθ′ ü + a_θ in the u equation and the
normal-force rows) and the rails' vertical rates enter the creepages. The elements see the
track inputs of the linear model's maps (:mod:`raildyn.model.elements`: local = J q + E r +
E_slope r′, their velocity J q̇ + E_rate ṙ, built by each kind): r the alignment, level and
cross level under each station (:func:`_track_inputs`), so that a ``roll = "track"`` marker
rolls with the cant θc = c / (2 e0) under its body's station and an element anchored to the
track (``track_restraint``, a spring to ``"track"``) follows the alignment (and its slope) and
the level there. A kink of the track centre line y_k(s) (``[perturbation] kind = "kink"``)
shifts the contact bodies' table lookups by −y_k and their lateral velocity by −V y_k′ and
adds the forcing m_var V² y_k″, as the Talgo kernel does (docs/findings.md: its creepage is
that of a laterally shaken rail); the elements do not see it. Without either, the kernel
takes the code path it has without them.

The Nishimura air springs and the dampers' force–velocity curves are compiled laws of their
kinds (:mod:`raildyn.model.kinds`), as any element's. Not (yet) on this kernel: the cant
offsets of ``roll = "track"`` markers away from their
body's station (none in the shipped builders: the Talgo rodal's marker sits at its station).
A body's own stiffness (the carbody gravitational-roll option, −m g h) is a linear element
on its roll (the Talgo kernel: m g h sin φ with the frame's specific force; equal to first
order).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np
from numba.core import types
from numba.experimental import structref

from ..model.kind_laws import LAW_STAMP, element_law
from ..track.alignment import angles_by_distance_into
from .nonlinear import (
    _kink,
    _ppoly_into,
    _run_time,
    band_cholesky,
    band_solve,
    irregular_contact_geometry,
)
# the structure's arrays are read through borrowed(): no reference counting on the hot path
from .borrowed import borrowed
from .wheel_rail import contact_generalised_forces, normal_forces, wheel_contact_state

__all__ = ["DIAG_BODY", "DIAG_WHEEL", "FIELD_TYPES", "LAYOUT", "STRUCT_TYPE", "KernelData",
           "KernelStruct", "diagnostics_pass", "jacobian", "kernel_struct", "record", "rhs"]

DIAG_WHEEL = ("Q", "Y", "N", "contact_angle", "xi", "eta", "spin", "X", "T", "M", "a", "b")
"""Columns of the per-wheel diagnostics (n_contact, 2, 12): the Talgo kernel's."""
DIAG_BODY = ("w", "theta", "psi", "a_nc", "u_contact")
"""Columns of the per-contact-body diagnostics (n_contact, 5): the Talgo kernel's."""

# contact-table columns (raildyn.simulation.nonlinear, kernel_table)
_W, _TH, _GL, _RL, _EL, _CXL, _CYL, _W1, _TH1 = 0, 1, 3, 5, 7, 13, 15, 17, 18
# the table columns a contact body keeps for its wheels (γ, r, e, curvatures; left, right)
_KEEP = (_GL, _GL + 1, _RL, _RL + 1, _EL, _EL + 1, _CXL, _CXL + 1, _CYL, _CYL + 1)
_NKEEP = 10

FIELD_TYPES = {
    "i": types.int64, "f": types.float64,
    "i1": types.int64[::1], "i2": types.int64[:, ::1],
    "f1": types.float64[::1], "f2": types.float64[:, ::1], "f3": types.float64[:, :, ::1],
}
"""The type codes of :data:`LAYOUT`: int64 or float64 scalars, C-contiguous arrays of 1–3
dimensions."""

LAYOUT = (
    # (name, type code of FIELD_TYPES, meaning)
    # sizes
    ("nq", "i", "number of independent coordinates q"),
    ("nb", "i", "number of body degrees of freedom b"),
    ("ns", "i", "number of internal states"),
    ("n_ct", "i", "number of contact bodies (wheelsets, rodales)"),
    ("n_el", "i", "number of force elements"),
    # state layout
    ("pos_q", "i1", "state index of each q"),
    ("pos_v", "i1", "state index of each q̇"),
    ("pos_s", "i1", "state index of each internal state (length ≥ 1)"),
    # kinematics b = T′ q + b_off
    ("t_ptr", "i1", "CSR row pointers of T′ (nb + 1)"),
    ("t_idx", "i1", "CSR columns (q) of T′"),
    ("t_val", "f1", "CSR values of T′"),
    ("g_ptr", "i1", "CSR row pointers of −A⁻¹ restricted to the offset rows (nb + 1)"),
    ("g_idx", "i1", "CSR columns (offset rows)"),
    ("g_val", "f1", "CSR values"),
    ("or_ptr", "i1", "pointers of the terms of each offset row (n_off + 1)"),
    ("or_pair", "i1", "frame pair of each term"),
    ("or_dof", "i1", "body dof (0 y … 4 yaw) of each term"),
    ("or_coef", "f1", "coefficient of each term"),
    # track frames
    ("pt_x", "f1", "positions along the train of the frame points [m]"),
    ("pair_b", "i1", "point of the body's station of each frame pair"),
    ("pair_m", "i1", "point of the other station of each frame pair"),
    ("pair_mid", "i1", "mid point of each frame pair"),
    ("pair_h", "f1", "body reference height above the rail plane of each pair [m]"),
    ("s_rear", "f", "track position of the train's x = 0 at t = 0 [m]"),
    ("trk_s_start", "f1", "alignment: segment starts [m]"),
    ("trk_kappa0", "f1", "alignment: curvature at segment start [1/m]"),
    ("trk_dkappa", "f1", "alignment: curvature slope [1/m²]"),
    ("trk_cross0", "f1", "alignment: cross level at segment start [m]"),
    ("trk_dcross", "f1", "alignment: cross-level slope [-]"),
    ("trk_heading0", "f1", "alignment: heading at segment start [rad]"),
    ("trk_contact_distance", "f", "alignment: 2 e0 [m]"),
    # bodies
    ("body_pt", "i1", "frame point of each body's station"),
    ("body_dof", "i2", "(n_bodies, 5) index in b of y, z, roll, pitch, yaw (−1: held)"),
    ("body_mass", "f1", "mass of each body [kg]"),
    ("body_inertia", "f2", "(n_bodies, 3) Ix, Iy, Iz [kg m²]"),
    ("body_gyro", "f1", "spin inertia / wheel radius of each body [kg m]"),
    # contact bodies
    ("ct_body", "i1", "body of each contact body"),
    ("ct_solid", "i1", "1 solid axle, 0 independent wheels"),
    ("ct_law", "i2", "(n_ct, 2) creep law number of each contact body's left and right wheel "
               "(raildyn.contact.creep LAW_IDS; 0 none)"),
    # elements
    ("el_law", "i1", "compiled law number (raildyn.model.kind_laws.LAW_IDS)"),
    ("el_row", "i1", "pointers of each element's local rows (n_el + 1)"),
    ("el_par", "i1", "offset of each element's parameters in par"),
    ("el_state", "i1", "offset of each element's internal states"),
    ("par", "f1", "all elements' law parameters"),
    ("l_ptr", "i1", "CSR row pointers of L (local rows over b)"),
    ("l_idx", "i1", "CSR columns (b) of L"),
    ("l_val", "f1", "CSR values of L"),
    ("l_pair", "i1", "frame pair of each entry of L (−1: none)"),
    ("l_dof", "i1", "body dof (0 … 4) of each entry of L"),
    ("l_d0", "f1", "reference deflection of each local row (couplers: their static deflection)"),
    ("x_ptr", "i1", "CSR row pointers of the reaction-only rows (roll = 'track' markers)"),
    ("x_idx", "i1", "CSR columns of the reaction-only rows"),
    ("x_val", "f1", "CSR values of the reaction-only rows"),
    # mass
    ("mband0", "f2", "constant mass matrix T′ᵀ M_b T′ in band storage of the permuted order"),
    ("bw", "i", "half bandwidth of the mass matrix"),
    ("perm", "i1", "permuted order of q for the mass solve"),
    ("iperm", "i1", "inverse of perm"),
    # physics constants
    ("speed", "f", "V0: speed at t = 0 [m/s]"),
    ("acceleration", "f", "dV/dt of the speed ramp V(t) = max(V0 + a t, V_min) [m/s²]"),
    ("speed_min", "f", "V_min, the floor of the speed ramp [m/s]"),
    ("body_fz", "f1", "dead vertical load on each body beyond its weight (+ up) [N]"),
    ("normal_passes", "i", ("passes of the normal forces per call: 1 without the accelerations, "
                            "2 with those of the first pass in the multipliers (the rig)")),
    ("joly_saturation", "i", ("Joly contact: 1 saturates the linear Kalker forces at μN "
                              "(Johnson–Vermeulen) for creep laws 2 and 3, 0 keeps them linear")),
    ("gravity", "f", "g [m/s²]"),
    ("mode", "i", "contact model: 0 table, 1 Joly"),
    ("r0", "f", "nominal rolling radius [m]"),
    ("e0", "f", "half distance of the contact points [m]"),
    ("estar", "f", "E / (2 (1 − ν²)) [Pa]"),
    ("shear", "f", "G [Pa]"),
    ("poisson", "f", "ν [-]"),
    ("mu", "f", "friction coefficient [-]"),
    ("correction", "f", "Kalker coefficient factor [-]"),
    ("kappa", "f", "Joly: roll slope ∂θ/∂u [rad/m]"),
    ("w_uu", "f", "Joly: ∂²w/∂u² [1/m]"),
    ("w_psipsi", "f", "Joly: ∂²w/∂ψ² [m/rad²]"),
    ("gamma_slope", "f", "Joly: ∂γ/∂u [rad/m]"),
    ("conicity", "f", "Joly: equivalent conicity [-]"),
    ("gamma0", "f", "Joly: nominal contact angle [rad]"),
    ("f11", "f", "Kalker f11 [N]"),
    ("f22", "f", "Kalker f22 [N]"),
    ("f23", "f", "Kalker f23 [N m]"),
    ("f33", "f", "Kalker f33 [N m²]"),
    ("spin_radius", "f", "rolling radius of a centred solid axle [m]"),
    ("tab_x0", "f", "contact table: first u [m]"),
    ("tab_dx", "f", "contact table: u step [m]"),
    ("tab_c", "f3", "contact table: cubic coefficients (4, n, 19)"),
    # work arrays (written by the kernel)
    ("w_q", "f1", "q"), ("w_v", "f1", "q̇"), ("w_s", "f1", "internal states"),
    ("w_sdot", "f1", "their rates"),
    ("w_Q", "f1", "generalised forces"), ("w_acc", "f1", "accelerations (permuted order)"),
    ("w_B", "f2", "mass band / Cholesky factor"), ("w_b", "f1", "b"), ("w_bd", "f1", "ḃ"),
    ("w_boffdd", "f1", "b̈_off"), ("w_F", "f1", "body forces"),
    ("w_Fr", "f1", "reaction-only body forces"),
    ("w_off", "f1", "offset rows o"), ("w_offd", "f1", "ȯ"), ("w_offdd", "f1", "ö"),
    ("w_delta", "f2", "(n_pairs, 5) δ"), ("w_deltad", "f2", "δ̇"), ("w_deltadd", "f2", "δ̈"),
    ("w_ps", "f1", "track positions of the frame points"),
    ("w_ang", "f2", "(6, n_pts) frame angles"),
    ("w_d", "f1", "local deflections"), ("w_dd", "f1", "local rates"),
    ("w_f", "f1", "local forces"),
    ("w_ct", "f2", ("(n_ct, 18) contact geometry: u, u̇, Γw′, Γw″, Γθ′, Γθ″, w_ψ, m_var, then the "
                    "table's γ, r, e, curvatures x and y of the left and right wheels")),
    ("w_gval", "f1", "table values"), ("w_gder", "f1", "table derivatives"),
    ("w_wk", "f1", "per-wheel contact scratch (32)"),
    ("w_N", "f2", "(n_ct, 2) normal forces of the last call"),
    ("w_dT", "f2", "(n_ct, 2) dT/dN of the last call"),
    ("diag_w", "f3", "(n_ct, 2, 12) wheel diagnostics (DIAG_WHEEL)"),
    ("diag_r", "f2", "(n_ct, 5) contact-body diagnostics (DIAG_BODY)"),
    ("jac_typ", "f1", "typical size of each state for the difference steps [m, rad, m/s, rad/s]"),
    ("w_jf0", "f1", "Jacobian scratch: ẋ at the point"),
    ("w_jf1", "f1", "Jacobian scratch: perturbed ẋ"),
    ("w_jxp", "f1", "Jacobian scratch: perturbed state"),
    ("half_band", "i", "half bandwidth of the Jacobian kept (states)"),
    ("st_kind", "i1", "kind of each state: 0 position, 1 velocity, 2 internal"),
    ("st_index", "i1", "coordinate or internal-state number of each state"),
    ("col_ptr", "i1", "pointers of the states of each colour of the Jacobian (n_colours + 1)"),
    ("col_idx", "i1", "states of each colour"),
    ("pat_ptr", "i1", "pointers of each state's force rows (n_states + 1)"),
    ("pat_idx", "i1", ("force rows (Q 0 … nq − 1, then the internal-state rates) each state "
                       "reaches")),
    ("w_Q0", "f1", "Jacobian: Q at the point"),
    ("w_S0", "f1", "Jacobian: internal rates at the point"),
    ("w_a0", "f1", "Jacobian: accelerations at the point"), ("w_vec", "f1", "Jacobian: ∂Q/∂x_c"),
    ("w_dm", "f1", "Jacobian: ∂m_var/∂u of each contact body"),
    ("jac_contact_reuse", "i", ("1: the Jacobian's perturbed evaluations reuse the forces of the "
                                "contact bodies whose inputs they leave unchanged (exact); 0: not")),
    ("w_reuse", "i1", ("(1,) Jacobian: 2 store each contact body's inputs and forces, 1 reuse them "
                       "where the inputs are unchanged, 0 neither")),
    ("w_ckey", "f2", ("(n_ct, 8) Jacobian: contact body inputs u, u̇, ψ, ψ̇, F_z, F_φ, F_z, F_φ "
                      "(reaction)")),
    ("w_cout", "f2", "(n_ct, 3) Jacobian: contact body generalised forces on u, ψ and lift-offs"),
    # track irregularities and kink (module docstring, "Track irregularities and kinks")
    ("has_irr", "i", "1: track irregularities (the rails' splines irr_c), 0: a perfect track"),
    ("irr_x0", "f", "irregularities: first grid distance [m]"),
    ("irr_dx", "f", "irregularities: grid step [m]"),
    ("irr_c", "f3", ("irregularities: cubic coefficients (4, n, 8) of y_L, y_R, z_L, z_R [m] and "
                     "their s-derivatives (raildyn.simulation.excitation.rail_spline)")),
    ("has_kink", "i", "1: a kink of the track centre line under the contact bodies"),
    ("kink_amp", "f", "kink: amplitude A [m]"),
    ("kink_pos", "f", "kink: distance where it starts [m]"),
    ("kink_len", "f", "kink: length [m]"),
    ("st_x", "f1", "position along the train of each station's track inputs [m] (length ≥ 1)"),
    ("e_ptr", "i1", "CSR row pointers of the local rows' track-input terms (n_rows + 1)"),
    ("e_inp", "i1", "input of each term: 3 × station + channel (alignment, level, cross level)"),
    ("e_val", "f1", "coefficient of the input in the deflection (the element's E)"),
    ("e_slope", "f1", "coefficient of the input's slope d/ds in the deflection (E_slope) [m]"),
    ("e_rate", "f1", "coefficient of the input's rate in the local velocity (E_rate, else E)"),
    ("w_inp", "f2", "(3, n_inputs ≥ 1) track inputs r [m], slopes r′ [-], rates ṙ [m/s]"),
    ("w_rail", "f2", ("(n_ct, 9) contact body on the rails: a_w, a_θ (ẅ = Γw′ ü + a_w), lateral "
                      "velocity for the creepages, ż_L, ż_R, table lookups u_L, u_R, u relative to "
                      "the rails, V² y_k″ of the kink")),
    ("w_ival", "f1", "rails' spline values (8)"), ("w_ider", "f1", "rails' spline derivatives (8)"),
    ("w_gvalR", "f1", "right wheel's table values (19)"),
    ("w_gderR", "f1", "right wheel's table derivatives (19)"),
)

KernelData = namedtuple("KernelData", [name for name, _, _ in LAYOUT])
"""The kernel's named data as Python sees it (fields, types and meaning: :data:`LAYOUT`);
the kernel takes the same fields as a :class:`KernelStruct` (:func:`kernel_struct`)."""


@structref.register
class KernelStructType(types.StructRef):
    """numba type of :class:`KernelStruct` (fields: :data:`LAYOUT`)."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class KernelStruct(structref.StructRefProxy):
    """The kernel's named data as one numba structure (a pointer to unbox per call, where a
    named tuple of ~100 arrays costs ~15 µs per call from Python)."""


structref.define_proxy(KernelStruct, KernelStructType, [name for name, _, _ in LAYOUT])

STRUCT_TYPE = KernelStructType([(name, FIELD_TYPES[code]) for name, code, _ in LAYOUT])
"""The one numba type of every kernel structure (the field types of :data:`LAYOUT`): fixed,
so that the structure's constructor and the direct CVODE callbacks
(:mod:`raildyn.simulation.topology_direct`) are compiled once and cached on disk."""


@numba.njit(cache=True)
def _new_struct(fields):
    # numba's own constructor of a proxy class is compiled in every process (~10 s for ~150
    # fields); this cached one is loaded instead
    return KernelStruct(*fields)


def kernel_struct(data: KernelData) -> KernelStruct:
    """The :class:`KernelStruct` of ``data`` (same arrays, shared: writes from Python into an
    array of ``data`` are seen by the kernel). Field names and types are checked against
    :data:`LAYOUT` (``ValueError`` naming the field)."""
    names = [name for name, _, _ in LAYOUT]
    if tuple(names) != tuple(getattr(data, "_fields", ())):
        raise ValueError("kernel data fields differ from LAYOUT")
    values = tuple(getattr(data, n) for n in names)
    for (name, code, _), value in zip(LAYOUT, values):
        if not _has_type(value, code):
            raise ValueError(f"kernel data field {name!r} is {numba.typeof(value)}; LAYOUT "
                             f"gives {FIELD_TYPES[code]}")
    st = _new_struct(values)
    if numba.typeof(st) != STRUCT_TYPE:         # (what _has_type does not see)
        raise ValueError(f"kernel structure of type {numba.typeof(st)}, not STRUCT_TYPE")
    return st


def _has_type(value, code: str) -> bool:
    """Whether ``value`` has the numba type of ``code`` (:data:`FIELD_TYPES`), checked with
    numpy (numba's typeof of ~160 fields costs milliseconds)."""
    if len(code) == 1:
        if code == "i":
            return isinstance(value, (int, np.int64)) and not isinstance(value, bool)
        return isinstance(value, (float, np.float64))
    return (isinstance(value, np.ndarray) and value.ndim == int(code[1])
            and value.dtype == (np.int64 if code[0] == "i" else np.float64)
            and value.flags.c_contiguous and value.flags.writeable and value.flags.aligned)


@numba.njit(cache=True, inline="always")
def _speed(D, t):
    """(V(t), distance run since t = 0) of the speed ramp V(t) = max(V0 + a t, V_min)
    [m/s, m] (a = 0: a constant speed)."""
    V0 = D.speed
    a = D.acceleration
    if a == 0.0:
        return V0, V0 * t
    V = V0 + a * t
    vmin = D.speed_min
    if V >= vmin:
        return V, (V0 + 0.5 * a * t) * t
    # the ramp reached V_min at t1 = (V_min − V0) / a and stays there
    t1 = max((vmin - V0) / a, 0.0)
    return vmin, (V0 + 0.5 * a * t1) * t1 + vmin * (t - t1)


@numba.njit(cache=True, inline="always")
def _frames(t, D, static):
    """Frame angles at every frame point and the δ of every frame pair (module docstring)."""
    pt_x = borrowed(D.pt_x)
    V, dist = _speed(D, t)
    ps = borrowed(D.w_ps)
    for p in range(ps.shape[0]):
        ps[p] = D.s_rear + pt_x[p] + dist
    ang = borrowed(D.w_ang)
    angles_by_distance_into(ps, D.trk_s_start, D.trk_kappa0, D.trk_dkappa, D.trk_cross0,
                            D.trk_dcross, D.trk_heading0, D.trk_contact_distance, ang)
    V2 = V * V
    pair_b = borrowed(D.pair_b)
    pair_m = borrowed(D.pair_m)
    pair_mid = borrowed(D.pair_mid)
    pair_h = borrowed(D.pair_h)
    w_delta = borrowed(D.w_delta)
    w_deltad = borrowed(D.w_deltad)
    w_deltadd = borrowed(D.w_deltadd)
    for k in range(pair_b.shape[0]):
        b = pair_b[k]
        m = pair_m[k]
        mid = pair_mid[k]
        H = pair_h[k]
        ds = ps[b] - ps[m]
        daz = ang[2, b] - ang[2, m]
        dax = ang[3, b] - ang[3, m]
        Y = ds / 6.0 * (4.0 * (ang[2, mid] - ang[2, m]) + daz)
        w_delta[k, 0] = Y - dax * H
        w_delta[k, 2] = dax
        w_delta[k, 4] = daz
        Yd = V * (daz - ang[0, m] * ds)
        daxd = V * (ang[4, b] - ang[4, m])
        w_deltad[k, 0] = Yd - daxd * H
        w_deltad[k, 2] = daxd
        w_deltad[k, 4] = V * (ang[0, b] - ang[0, m])
        Ydd = V2 * (ang[0, b] - ang[0, m] - ang[1, m] * ds)
        daxdd = V2 * (ang[5, b] - ang[5, m])
        w_deltadd[k, 0] = Ydd - daxdd * H
        w_deltadd[k, 2] = daxdd
        w_deltadd[k, 4] = V2 * (ang[1, b] - ang[1, m])


@numba.njit(cache=True, inline="always")
def _contact_geometry(D, c, u, ud, psi):
    """Γw, Γθ and their derivatives at u (table or Joly): (w, w1, w2, th, th1, th2, w_ψ)."""
    if D.mode == 0:
        w_gder = borrowed(D.w_gder)
        g = borrowed(D.w_gval)
        _ppoly_into(g, w_gder, D.tab_x0, D.tab_dx, borrowed(D.tab_c), u)
        return (g[_W], g[_W1], w_gder[_W1], g[_TH], g[_TH1], w_gder[_TH1], 0.0)
    return (0.5 * D.w_uu * u * u + 0.5 * D.w_psipsi * psi * psi, D.w_uu * u, D.w_uu,
            D.kappa * u, D.kappa, 0.0, D.w_psipsi * psi)


@numba.njit(cache=True, inline="always")
def _row_inputs(D, row, s, sd):
    """Deflection ``s`` and rate ``sd`` of local row ``row`` with its track-input terms
    E r + E_slope r′ and E_rate ṙ added (the element's maps, :mod:`raildyn.model.elements`;
    the inputs of :func:`_track_inputs`)."""
    e_inp = borrowed(D.e_inp)
    e_ptr = borrowed(D.e_ptr)
    e_rate = borrowed(D.e_rate)
    e_slope = borrowed(D.e_slope)
    e_val = borrowed(D.e_val)
    inp = borrowed(D.w_inp)
    for k in range(e_ptr[row], e_ptr[row + 1]):
        i = e_inp[k]
        s += e_val[k] * inp[0, i] + e_slope[k] * inp[1, i]
        sd += e_rate[k] * inp[2, i]
    return s, sd


@numba.njit(cache=True)
def _track_inputs(t, D, static):
    """The track inputs r of every station (alignment y_a = (y_L + y_R)/2, level
    z_v = (z_L + z_R)/2, cross level c = z_L − z_R [m]: the linear model's channels,
    :data:`raildyn.model.track_inputs.INPUT_CHANNELS`) at its own distance
    s = s_rear + x_station + ∫V dt, their slopes d/ds and rates V d/ds (zero for a standing
    train, ``static``), into ``D.w_inp``."""
    st_x = borrowed(D.st_x)
    V, dist = _speed(D, t)
    rate = 0.0 if static else V
    iv = borrowed(D.w_ival)
    idr = borrowed(D.w_ider)
    inp = borrowed(D.w_inp)
    for k in range(D.st_x.shape[0]):
        _ppoly_into(iv, idr, D.irr_x0, D.irr_dx, D.irr_c, D.s_rear + st_x[k] + dist)
        ya1 = 0.5 * (idr[0] + idr[1])
        zv1 = 0.5 * (idr[2] + idr[3])
        c1 = idr[2] - idr[3]
        inp[0, 3 * k] = 0.5 * (iv[0] + iv[1])
        inp[0, 3 * k + 1] = 0.5 * (iv[2] + iv[3])
        inp[0, 3 * k + 2] = iv[2] - iv[3]
        inp[1, 3 * k] = ya1
        inp[1, 3 * k + 1] = zv1
        inp[1, 3 * k + 2] = c1
        inp[2, 3 * k] = rate * ya1
        inp[2, 3 * k + 1] = rate * zv1
        inp[2, 3 * k + 2] = rate * c1


@numba.njit(cache=True, inline="always")
def _contact_columns(D, ct, bi, w1, w2, th1, th2, wpsi, right_own):
    """A contact body's ``w_ct`` row past u, u̇: the rigid contact functions' slopes Γw′, Γw″,
    Γθ′, Γθ″, Joly's ∂w/∂ψ, the body's mass on u (m Γw′² + I_x Γθ′²) and, on tabulated
    contact, the table columns its wheels' forces read (the right wheel's from its own lookup
    when ``right_own``: on irregular track each wheel reads the table at its own rail)."""
    body_inertia = borrowed(D.body_inertia)
    body_mass = borrowed(D.body_mass)
    w_gval = borrowed(D.w_gval)
    w_gvalR = borrowed(D.w_gvalR)
    ct[2] = w1
    ct[3] = w2
    ct[4] = th1
    ct[5] = th2
    ct[6] = wpsi
    ct[7] = body_mass[bi] * w1 * w1 + body_inertia[bi, 0] * th1 * th1
    if D.mode == 0:
        for k in range(_NKEEP):
            # the left wheel's columns (even k) from its lookup, the right wheel's from its own
            ct[8 + k] = w_gvalR[_KEEP[k]] if (k % 2 == 1 and right_own) \
                else w_gval[_KEEP[k]]


@numba.njit(cache=True)
def _rail_geometry(t, D, static):
    """The contact bodies on irregular or kinked track (the Talgo kernel's laws): each body's
    lateral displacement from the kinked centre line u − y_k (y_k, y_k′, y_k″ of
    :func:`raildyn.simulation.nonlinear._kink` at the body's distance); on irregular track
    each wheel's side of the table read at its own rail and the rails' heights lifting and
    rolling the body (:func:`raildyn.simulation.nonlinear.irregular_contact_geometry`). It
    overwrites the perfect-track geometry of the contact bodies (their z, roll and rates in
    b, ḃ, their ``w_ct`` rows) and fills their ``w_rail`` rows."""
    body_dof = borrowed(D.body_dof)
    body_pt = borrowed(D.body_pt)
    ct_body = borrowed(D.ct_body)
    w_ct = borrowed(D.w_ct)
    w_rail = borrowed(D.w_rail)
    V = _speed(D, t)[0]
    b = borrowed(D.w_b)
    bd = borrowed(D.w_bd)
    ps = borrowed(D.w_ps)
    if D.has_irr == 1:
        _track_inputs(t, D, static)
    for c in range(D.n_ct):
        bi = ct_body[c]
        dof = body_dof[bi]
        u = b[dof[0]]
        ud = bd[dof[0]]
        psi = b[dof[4]]
        s = ps[body_pt[bi]]
        yk = 0.0
        yk1 = 0.0
        yk2 = 0.0
        if D.has_kink == 1:
            yk, yk1, yk2 = _kink(s, D.kink_amp, D.kink_pos, D.kink_len)
        uc = u - yk
        ucd = ud - V * yk1
        ct = w_ct[c]
        rl = w_rail[c]
        if D.has_irr == 1:
            _ppoly_into(D.w_ival, D.w_ider, D.irr_x0, D.irr_dx, D.irr_c, s)
            (w, th, w1, th1, w2, th2, wd, thd, aw, ath, uL, uR, zLd, zRd, _, _,
             urel) = irregular_contact_geometry(D.w_ival, D.w_ider, D.w_gval, D.w_gder,
                                                D.w_gvalR, D.w_gderR, uc, ucd,
                                                0.0 if static else V, D.r0, D.e0, D.mode,
                                                D.tab_x0, D.tab_dx, D.tab_c, D.w_uu, D.kappa)
            wpsi = 0.0
            if D.mode == 1:
                w += 0.5 * D.w_psipsi * psi * psi
                wpsi = D.w_psipsi * psi
            uout = urel
        else:
            w, w1, w2, th, th1, th2, wpsi = _contact_geometry(D, c, uc, ucd, psi)
            wd = w1 * ucd
            thd = th1 * ucd
            aw = w2 * ucd * ucd
            ath = th2 * ucd * ucd
            uL = uc
            uR = uc
            zLd = 0.0
            zRd = 0.0
            uout = uc
        b[dof[1]] = w
        b[dof[2]] = th
        bd[dof[1]] = wd
        bd[dof[2]] = thd
        _contact_columns(D, ct, bi, w1, w2, th1, th2, wpsi, D.has_irr == 1)
        rl[0] = aw
        rl[1] = ath
        rl[2] = ucd
        rl[3] = zLd
        rl[4] = zRd
        rl[5] = uL
        rl[6] = uR
        rl[7] = uout
        rl[8] = V * V * yk2


@numba.njit(cache=True)
def _forces(t, x, D, static, want_diag, xdot):
    """Generalised forces Q (``D.w_Q``) and internal-state rates (``w_sdot``) at (t, x);
    returns the number of wheels with a negative normal force. ``want_diag`` 1 fills the
    diagnostics, −1 also uses the accelerations in ``xdot`` for the normal forces."""
    body_fz = borrowed(D.body_fz)
    w_F = borrowed(D.w_F)
    w_Q = borrowed(D.w_Q)
    V = _speed(D, t)[0]
    g = D.gravity
    nq = D.nq
    nb = D.nb
    t_ptr = borrowed(D.t_ptr)
    t_idx = borrowed(D.t_idx)
    t_val = borrowed(D.t_val)
    g_ptr = borrowed(D.g_ptr)
    g_idx = borrowed(D.g_idx)
    g_val = borrowed(D.g_val)
    or_ptr = borrowed(D.or_ptr)
    or_pair = borrowed(D.or_pair)
    or_dof = borrowed(D.or_dof)
    or_coef = borrowed(D.or_coef)
    w_delta = borrowed(D.w_delta)
    w_deltad = borrowed(D.w_deltad)
    w_deltadd = borrowed(D.w_deltadd)
    w_off = borrowed(D.w_off)
    w_offd = borrowed(D.w_offd)
    w_offdd = borrowed(D.w_offdd)
    w_boffdd = borrowed(D.w_boffdd)
    w_Fr = borrowed(D.w_Fr)
    body_dof = borrowed(D.body_dof)
    body_mass = borrowed(D.body_mass)
    body_inertia = borrowed(D.body_inertia)
    body_gyro = borrowed(D.body_gyro)
    body_pt = borrowed(D.body_pt)
    ct_body = borrowed(D.ct_body)
    el_row = borrowed(D.el_row)
    el_law = borrowed(D.el_law)
    el_par = borrowed(D.el_par)
    el_state = borrowed(D.el_state)
    l_ptr = borrowed(D.l_ptr)
    l_idx = borrowed(D.l_idx)
    l_val = borrowed(D.l_val)
    l_pair = borrowed(D.l_pair)
    l_dof = borrowed(D.l_dof)
    l_d0 = borrowed(D.l_d0)
    x_ptr = borrowed(D.x_ptr)
    x_idx = borrowed(D.x_idx)
    x_val = borrowed(D.x_val)
    par = borrowed(D.par)
    w_s = borrowed(D.w_s)
    w_sdot = borrowed(D.w_sdot)
    w_ct = borrowed(D.w_ct)
    pos_q = borrowed(D.pos_q)
    pos_v = borrowed(D.pos_v)
    pos_s = borrowed(D.pos_s)
    q = borrowed(D.w_q)
    v = borrowed(D.w_v)
    for i in range(nq):
        q[i] = x[pos_q[i]]
        v[i] = 0.0 if static else x[pos_v[i]]
        w_Q[i] = 0.0
    for i in range(D.ns):
        w_s[i] = x[pos_s[i]]
        w_sdot[i] = 0.0
    _frames(t, D, static)
    ang = borrowed(D.w_ang)
    # offset rows and the body degrees of freedom
    for r in range(or_ptr.shape[0] - 1):
        o = 0.0
        od = 0.0
        odd = 0.0
        for k in range(or_ptr[r], or_ptr[r + 1]):
            pr = or_pair[k]
            dof = or_dof[k]
            cf = or_coef[k]
            o += cf * w_delta[pr, dof]
            od += cf * w_deltad[pr, dof]
            odd += cf * w_deltadd[pr, dof]
        w_off[r] = o
        w_offd[r] = od
        w_offdd[r] = odd
    b = borrowed(D.w_b)
    bd = borrowed(D.w_bd)
    for i in range(nb):
        s = 0.0
        sd = 0.0
        for k in range(t_ptr[i], t_ptr[i + 1]):
            s += t_val[k] * q[t_idx[k]]
            sd += t_val[k] * v[t_idx[k]]
        sdd = 0.0
        for k in range(g_ptr[i], g_ptr[i + 1]):
            s += g_val[k] * w_off[g_idx[k]]
            sd += g_val[k] * w_offd[g_idx[k]]
            sdd += g_val[k] * w_offdd[g_idx[k]]
        b[i] = s
        bd[i] = sd
        w_boffdd[i] = sdd
        w_F[i] = 0.0
        w_Fr[i] = 0.0
    # contact bodies: z, roll from the rigid contact functions
    for c in range(D.n_ct):
        dof = body_dof[ct_body[c]]
        u = b[dof[0]]
        ud = bd[dof[0]]
        psi = b[dof[4]]
        w, w1, w2, th, th1, th2, wpsi = _contact_geometry(D, c, u, ud, psi)
        b[dof[1]] = w
        b[dof[2]] = th
        bd[dof[1]] = w1 * ud
        bd[dof[2]] = th1 * ud
        w_boffdd[dof[1]] = 0.0
        w_boffdd[dof[2]] = 0.0
        ct = w_ct[c]
        ct[0] = u
        ct[1] = ud
        _contact_columns(D, ct, ct_body[c], w1, w2, th1, th2, wpsi, False)
    if D.has_irr == 1 or D.has_kink == 1:
        _rail_geometry(t, D, static)        # overwrites the contact bodies' z, roll, w_ct
    F = borrowed(D.w_F)
    # bodies: frame loads, inertia of the offsets' accelerations, spinning wheels
    for bi in range(body_pt.shape[0]):
        p = body_pt[bi]
        dof = body_dof[bi]
        m = body_mass[bi]
        Ix = body_inertia[bi, 0]
        Iy = body_inertia[bi, 1]
        Iz = body_inertia[bi, 2]
        ax = ang[3, p]
        sy = -(V * V * ang[0, p] * math.cos(ax) + g * math.sin(ax))
        sz = V * V * ang[0, p] * math.sin(ax) - g * math.cos(ax)
        if dof[0] >= 0:
            F[dof[0]] += m * (sy - w_boffdd[dof[0]])
        if dof[1] >= 0:
            F[dof[1]] += m * (sz - w_boffdd[dof[1]]) + body_fz[bi]
        if dof[2] >= 0:
            F[dof[2]] -= Ix * (V * V * ang[5, p] + w_boffdd[dof[2]])
        if dof[3] >= 0:
            F[dof[3]] -= Iy * w_boffdd[dof[3]]
        if dof[4] >= 0:
            F[dof[4]] -= Iz * (V * V * ang[1, p] + w_boffdd[dof[4]])
        gy = body_gyro[bi]
        if gy > 0.0 and dof[2] >= 0 and dof[4] >= 0:
            # angular momentum Iy V/r0 of the wheels: roll Iy Ω (ψ̇ + α̇z), yaw −Iy Ω (φ̇ + α̇x)
            F[dof[2]] += gy * V * (bd[dof[4]] + V * ang[0, p])
            F[dof[4]] -= gy * V * (bd[dof[2]] + V * ang[4, p])
    # force elements
    d = borrowed(D.w_d)
    dd = borrowed(D.w_dd)
    f = borrowed(D.w_f)
    for e in range(D.n_el):
        r0 = el_row[e]
        m = el_row[e + 1] - r0
        for li in range(m):
            row = r0 + li
            s = 0.0
            sd = 0.0
            for k in range(l_ptr[row], l_ptr[row + 1]):
                col = l_idx[k]
                val = l_val[k]
                s += val * b[col]
                sd += val * bd[col]
                pr = l_pair[k]
                if pr >= 0:
                    s += val * w_delta[pr, l_dof[k]]
                    sd += val * w_deltad[pr, l_dof[k]]
            if D.has_irr == 1:
                s, sd = _row_inputs(D, row, s, sd)
            d[li] = s - l_d0[row]
            dd[li] = sd
        element_law(el_law[e], d, dd, m, par, el_par[e], w_s, el_state[e], f,
                    w_sdot)
        for li in range(m):
            row = r0 + li
            fl = f[li]
            for k in range(l_ptr[row], l_ptr[row + 1]):
                F[l_idx[k]] -= l_val[k] * fl
            for k in range(x_ptr[row], x_ptr[row + 1]):
                w_Fr[x_idx[k]] -= x_val[k] * fl
    # generalised forces of the body forces (contact rows excepted: their T′ rows are empty)
    Q = borrowed(D.w_Q)
    for i in range(nb):
        fi = F[i]
        for k in range(t_ptr[i], t_ptr[i + 1]):
            Q[t_idx[k]] += t_val[k] * fi
    nlift = 0
    for c in range(D.n_ct):
        nlift += _contact_forces(t, D, c, want_diag, xdot, static)
    return nlift


@numba.njit(cache=True, inline="always")
def _contact_forces(t, D, c, want_diag, xdot, static):
    """Contact body c: the generalised forces of its eliminated z, φ and of the wheel–rail
    forces (:mod:`raildyn.simulation.wheel_rail`, the Talgo kernel's too; module docstring)."""
    body_dof = borrowed(D.body_dof)
    body_inertia = borrowed(D.body_inertia)
    body_mass = borrowed(D.body_mass)
    body_pt = borrowed(D.body_pt)
    ct_body = borrowed(D.ct_body)
    ct_solid = borrowed(D.ct_solid)
    ct_law = borrowed(D.ct_law)
    diag_r = borrowed(D.diag_r)
    pos_v = borrowed(D.pos_v)
    t_idx = borrowed(D.t_idx)
    t_ptr = borrowed(D.t_ptr)
    t_val = borrowed(D.t_val)
    w_N = borrowed(D.w_N)
    w_ckey = borrowed(D.w_ckey)
    w_cout = borrowed(D.w_cout)
    w_ct = borrowed(D.w_ct)
    w_dT = borrowed(D.w_dT)
    w_rail = borrowed(D.w_rail)
    w_reuse = borrowed(D.w_reuse)
    V = _speed(D, t)[0]
    g = D.gravity
    bi = ct_body[c]
    dof = body_dof[bi]
    iy = dof[0]
    iz = dof[1]
    ir = dof[2]
    iw = dof[4]
    b = borrowed(D.w_b)
    bd = borrowed(D.w_bd)
    F = borrowed(D.w_F)
    Fr = borrowed(D.w_Fr)
    Q = borrowed(D.w_Q)
    ct = w_ct[c]
    u = ct[0]
    ud = ct[1]
    w1 = ct[2]
    w2 = ct[3]
    th1 = ct[4]
    th2 = ct[5]
    wpsi = ct[6]
    mr = body_mass[bi]
    Ixr = body_inertia[bi, 0]
    w = b[iz]
    th = b[ir]
    thd = bd[ir]
    wd = bd[iz]
    psi = b[iw]
    p = body_pt[bi]
    ang = borrowed(D.w_ang)
    azd = V * ang[0, p]
    psid = bd[iw]
    solid = ct_solid[c]
    # the Jacobian's perturbed evaluations (w_reuse 1): a contact body whose inputs are
    # those of the unperturbed one (w_reuse 2 stored them) gives its stored forces
    key = w_ckey[c]
    reuse = w_reuse[0]
    if reuse != 0 and want_diag == 0:
        same = (key[0] == u and key[1] == ud and key[2] == psi and key[3] == psid
                and key[4] == F[iz] and key[5] == F[ir] and key[6] == Fr[iz]
                and key[7] == Fr[ir])
        if reuse == 1 and same:
            out = w_cout[c]
            for k in range(t_ptr[iy], t_ptr[iy + 1]):
                Q[t_idx[k]] += t_val[k] * out[0]
            for k in range(t_ptr[iw], t_ptr[iw + 1]):
                Q[t_idx[k]] += t_val[k] * out[1]
            return int(out[2])
        if reuse == 2:
            key[0] = u
            key[1] = ud
            key[2] = psi
            key[3] = psid
            key[4] = F[iz]
            key[5] = F[ir]
            key[6] = Fr[iz]
            key[7] = Fr[ir]
    # through the eliminated z, φ (Γ′) and the velocity terms
    qu = w1 * F[iz] + th1 * F[ir] - (mr * w1 * w2 + Ixr * th1 * th2) * ud * ud
    rails = D.has_irr == 1 or D.has_kink == 1
    rl = w_rail[c]
    if rails:
        # ẅ = Γw′ ü + a_w, θ̈ = Γθ′ ü + a_θ on the rails (their rates in a_w, a_θ), and the
        # kink's forcing m_var V² y_k″ (the Talgo kernel's terms)
        qu = w1 * F[iz] + th1 * F[ir] - (mr * w1 * rl[0] + Ixr * th1 * rl[1]) + ct[7] * rl[8]
    qpsi = wpsi * F[iz]
    uddc = 0.0
    if want_diag < 0:
        for k in range(t_ptr[iy], t_ptr[iy + 1]):
            uddc += t_val[k] * xdot[pos_v[t_idx[k]]]
    # vertical and roll rows of the eliminated w, θ (multipliers, eq. 5.19)
    Rw = mr * (w2 * ud * ud + w1 * uddc) - (F[iz] + Fr[iz])
    Rt = Ixr * (th2 * ud * ud + th1 * uddc) - (F[ir] + Fr[ir])
    if rails:
        if want_diag < 0:
            uddc -= rl[8]               # ü relative to the kinked centre line
        Rw = mr * (rl[0] + w1 * uddc) - (F[iz] + Fr[iz])
        Rt = Ixr * (rl[1] + th1 * uddc) - (F[ir] + Fr[ir])
    wk = borrowed(D.w_wk)
    for wi in range(2):
        # on the rails (_rail_geometry): the wheel's lateral velocity, its rail's vertical
        # rate subtracted (ẇ − ż_i) and its own table lookup u − y_i
        ud_w = rl[2] if rails else ud
        wd_w = wd - rl[3 + wi] if rails else wd
        u_w = rl[5 + wi] if rails else u
        # this body's table row, kept by the geometry pass (w_ct[c, 8:]: _KEEP columns)
        wheel_contact_state(wk, wi, D.mode, ct_law[c, wi], V, ud_w, wd_w, u_w, psi, psid + azd,
                            thd, th, ct[8 + wi], ct[10 + wi], ct[12 + wi], ct[14 + wi],
                            ct[16 + wi], D.spin_radius, solid, D.estar, D.poisson, D.r0, D.e0,
                            D.gamma0, D.gamma_slope, D.conicity)
    # normal forces (wheel_rail.normal_forces), started from this body's previous call
    warm = w_N[c, 0] > 0.0 and w_N[c, 1] > 0.0
    (NL, NR, dTL, dTR, XL, TL, ML, haL, hbL, XR, TR, MR, haR, hbR) = normal_forces(
        wk, Rw, Rt, warm, w_N[c, 0], w_N[c, 1], w_dT[c, 0], w_dT[c, 1], D.mode,
        ct_law[c, 0], ct_law[c, 1], D.shear, D.mu, D.correction, D.f11, D.f22, D.f23, D.f33,
        solid, D.joly_saturation)
    w_N[c, 0] = NL
    w_N[c, 1] = NR
    w_dT[c, 0] = dTL
    w_dT[c, 1] = dTR
    qu, qpsi, nlift = contact_generalised_forces(wk, D.mode, th1, w1, qu, qpsi, NL, NR, XL, TL,
                                                 ML, haL, hbL, XR, TR, MR, haR, hbR, want_diag,
                                                 D.diag_w, c)
    if want_diag != 0:
        ax = ang[3, p]
        diag_r[c, 0] = w
        diag_r[c, 1] = th
        diag_r[c, 2] = psi
        diag_r[c, 3] = V * V * ang[0, p] * math.cos(ax) + g * math.sin(ax)
        diag_r[c, 4] = rl[7] if rails else u
    for k in range(t_ptr[iy], t_ptr[iy + 1]):
        Q[t_idx[k]] += t_val[k] * qu
    for k in range(t_ptr[iw], t_ptr[iw + 1]):
        Q[t_idx[k]] += t_val[k] * qpsi
    if reuse == 2 and want_diag == 0:
        out = w_cout[c]
        out[0] = qu
        out[1] = qpsi
        out[2] = nlift
    return nlift


@numba.njit(cache=True)
def _accelerations(D):
    """Solve M(q) a = Q (M = T′ᵀ M_b T′ + the contact bodies' m_var t tᵀ) by a banded
    Cholesky factorisation in the permuted order; a (coordinate order) in ``D.w_acc``."""
    nq = D.nq
    bw = D.bw
    B = borrowed(D.w_B)
    mband0 = borrowed(D.mband0)
    w_ct = borrowed(D.w_ct)
    body_dof = borrowed(D.body_dof)
    ct_body = borrowed(D.ct_body)
    t_ptr = borrowed(D.t_ptr)
    t_idx = borrowed(D.t_idx)
    t_val = borrowed(D.t_val)
    iperm = borrowed(D.iperm)
    perm = borrowed(D.perm)
    w_Q = borrowed(D.w_Q)
    for i in range(nq):
        for k in range(bw + 1):
            B[i, k] = mband0[i, k]
    for c in range(D.n_ct):
        iy = body_dof[ct_body[c], 0]
        mv = w_ct[c, 7]
        for k1 in range(t_ptr[iy], t_ptr[iy + 1]):
            a = iperm[t_idx[k1]]
            for k2 in range(t_ptr[iy], t_ptr[iy + 1]):
                bb = iperm[t_idx[k2]]
                if bb <= a:
                    B[a, a - bb] += mv * t_val[k1] * t_val[k2]
    rhs = borrowed(D.w_acc)
    for i in range(nq):
        rhs[i] = w_Q[perm[i]]
    ok = band_cholesky(B, bw)
    band_solve(B, bw, rhs)
    return ok


@numba.njit(cache=True)
def rhs(t, x, D, xdot, want_diag, static):
    """dx/dt at (t, x) into ``xdot`` (module docstring). ``static``: instead the generalised
    forces at zero velocity in the q slots and the internal-state rates. ``want_diag`` as in
    :func:`_forces`. Returns the number of wheels with a negative normal force."""
    perm = borrowed(D.perm)
    pos_q = borrowed(D.pos_q)
    pos_s = borrowed(D.pos_s)
    pos_v = borrowed(D.pos_v)
    w_Q = borrowed(D.w_Q)
    w_acc = borrowed(D.w_acc)
    w_reuse = borrowed(D.w_reuse)
    w_sdot = borrowed(D.w_sdot)
    w_v = borrowed(D.w_v)
    w_reuse[0] = 0            # (a Jacobian interrupted by an error leaves no reuse on)
    nlift = _forces(t, x, D, static, want_diag, xdot)
    if static:
        for i in range(D.nq):
            xdot[pos_q[i]] = w_Q[i]
        for i in range(D.ns):
            xdot[pos_s[i]] = w_sdot[i]
        return nlift
    if want_diag < 0:
        return nlift
    _accelerations(D)
    for i in range(D.nq):
        xdot[pos_q[i]] = w_v[i]
        xdot[pos_v[perm[i]]] = w_acc[i]
    if D.normal_passes > 1:
        # second pass: the normal forces with the first pass's accelerations
        nlift = _forces(t, x, D, static, _run_time(-1, D.nq), xdot)
        _accelerations(D)
        for i in range(D.nq):
            xdot[pos_v[perm[i]]] = w_acc[i]
    for i in range(D.ns):
        xdot[pos_s[i]] = w_sdot[i]
    return nlift


@numba.njit(cache=True, inline="always")
def _jset(J, r, c, value, band_offset):
    """Entry (r, c) of a full Jacobian (``band_offset`` < 0) or of SUNDIALS' band storage
    seen as an (n, ldim) array (entry at ``J[c, band_offset + r − c]``)."""
    if band_offset < 0:
        J[r, c] = value
    else:
        J[c, band_offset + r - c] = value


@numba.njit(cache=True)
def jacobian(t, x, D, J, band_offset, half_band=-1):
    """∂ẋ/∂x at (t, x), the entries within ``D.half_band`` of the diagonal (within
    ``half_band`` if smaller and ≥ 0: the direct CVODE backend's band), into ``J`` (full
    matrix for ``band_offset`` < 0, else SUNDIALS' band storage with stored upper bandwidth
    ``band_offset``; the rest is left untouched).

    Coloured forward differences (steps 1.5e-8 · max(|x_c|, typ_c)): the generalised forces
    and internal-state rates reach only the force rows ``pat_idx`` of each state (its
    elements' and bodies' coordinates), so the states of one colour (``col_idx``, no force
    row in common) are perturbed together in one force evaluation. The acceleration rows are
    M⁻¹ (∂Q/∂x_c − ∂M/∂x_c a) with the banded Cholesky factor of M at x (∂M/∂u: the contact
    bodies' m_var), the position rows the identity on the velocities. A contact body whose
    inputs (u, u̇, ψ, ψ̇ and the forces on its eliminated z, φ) a colour leaves bitwise unchanged
    gives the forces stored from the unperturbed evaluation instead of solving its normal
    forces again (``jac_contact_reuse``; the same numbers up to the Newton iteration's
    round-off, at 40 % of the cost of a colour on the 13-car set between power cars)."""
    n = x.shape[0]
    nq = D.nq
    ns = D.ns
    hb = D.half_band if half_band < 0 or half_band > D.half_band else half_band
    pat_ptr = borrowed(D.pat_ptr)
    pat_idx = borrowed(D.pat_idx)
    col_ptr = borrowed(D.col_ptr)
    col_idx = borrowed(D.col_idx)
    pos_v = borrowed(D.pos_v)
    pos_s = borrowed(D.pos_s)
    perm = borrowed(D.perm)
    w_Q = borrowed(D.w_Q)
    w_Q0 = borrowed(D.w_Q0)
    w_sdot = borrowed(D.w_sdot)
    w_S0 = borrowed(D.w_S0)
    jac_typ = borrowed(D.jac_typ)
    st_kind = borrowed(D.st_kind)
    st_index = borrowed(D.st_index)
    t_ptr = borrowed(D.t_ptr)
    t_idx = borrowed(D.t_idx)
    t_val = borrowed(D.t_val)
    w_a0 = borrowed(D.w_a0)
    w_dm = borrowed(D.w_dm)
    body_dof = borrowed(D.body_dof)
    ct_body = borrowed(D.ct_body)
    zero = _run_time(0, D.nq)
    no = zero != 0
    D.w_reuse[0] = 2 if D.jac_contact_reuse == 1 else 0
    _forces(t, x, D, no, zero, D.w_jf0)
    D.w_reuse[0] = 1 if D.jac_contact_reuse == 1 else 0
    for i in range(nq):
        w_Q0[i] = w_Q[i]
    for i in range(ns):
        w_S0[i] = w_sdot[i]
    for c in range(D.n_ct):
        ct = D.w_ct[c]
        bi = ct_body[c]
        w_dm[c] = 2.0 * (D.body_mass[bi] * ct[2] * ct[3] + D.body_inertia[bi, 0] * ct[4] * ct[5])
    _accelerations(D)                  # the factor stays in w_B (_forces leaves it alone)
    for i in range(nq):
        w_a0[perm[i]] = D.w_acc[i]
    for c in range(n):
        r0 = c - hb if c - hb > 0 else 0
        r1 = c + hb + 1 if c + hb + 1 < n else n
        for r in range(r0, r1):
            _jset(J, r, c, 0.0, band_offset)
    for i in range(nq):
        _jset(J, D.pos_q[i], pos_v[i], 1.0, band_offset)
    xp = borrowed(D.w_jxp)
    for i in range(n):
        xp[i] = x[i]
    vec = borrowed(D.w_vec)
    rhs_ = borrowed(D.w_acc)
    for g in range(col_ptr.shape[0] - 1):
        for k in range(col_ptr[g], col_ptr[g + 1]):
            c = col_idx[k]
            xp[c] = x[c] + 1.5e-8 * max(abs(x[c]), jac_typ[c])
        _forces(t, xp, D, no, zero, D.w_jf1)
        for k in range(col_ptr[g], col_ptr[g + 1]):
            c = col_idx[k]
            inv = 1.0 / (xp[c] - x[c])
            for i in range(nq):
                vec[i] = 0.0
            some = False
            for kk in range(pat_ptr[c], pat_ptr[c + 1]):
                r = pat_idx[kk]
                if r < nq:
                    vec[r] = (w_Q[r] - w_Q0[r]) * inv
                    some = True
            if st_kind[c] == 0:
                qi = st_index[c]
                for ci in range(D.n_ct):
                    iy = body_dof[ct_body[ci], 0]
                    tq = 0.0
                    ta = 0.0
                    for kk in range(t_ptr[iy], t_ptr[iy + 1]):
                        if t_idx[kk] == qi:
                            tq = t_val[kk]
                        ta += t_val[kk] * w_a0[t_idx[kk]]
                    if tq != 0.0:
                        cf = w_dm[ci] * tq * ta
                        for kk in range(t_ptr[iy], t_ptr[iy + 1]):
                            vec[t_idx[kk]] -= cf * t_val[kk]
                        some = True
            if some:
                for i in range(nq):
                    rhs_[i] = vec[perm[i]]
                band_solve(D.w_B, D.bw, rhs_)
                for i in range(nq):
                    row = pos_v[perm[i]]
                    if -hb <= row - c <= hb:
                        _jset(J, row, c, rhs_[i], band_offset)
            for kk in range(pat_ptr[c], pat_ptr[c + 1]):
                r = pat_idx[kk]
                if r >= nq:
                    row = pos_s[r - nq]
                    if -hb <= row - c <= hb:
                        _jset(J, row, c, (w_sdot[r - nq] - w_S0[r - nq]) * inv,
                              band_offset)
        for k in range(col_ptr[g], col_ptr[g + 1]):
            c = col_idx[k]
            xp[c] = x[c]
    D.w_reuse[0] = 0


@numba.njit(cache=True)
def diagnostics_pass(t, x, D, xdot):
    """ẋ at (t, x) into ``xdot`` with the diagnostics, then the contact quantities again with
    those accelerations in the normal forces (``D.diag_w``, ``D.diag_r``). Returns the number
    of wheels with a negative normal force.

    The same numbers as ``rhs(t, x, D, xdot, 1, False)`` followed by ``rhs(t, x, D, xdot, −1,
    False)``, at the cost of one pass and the contact loop: only the contact bodies' normal
    forces read the accelerations, and everything else they read (body forces, contact
    columns, rails) is the first pass's, still in the workspace. (The generalised forces
    ``w_Q`` are left with the contact terms added twice: no one reads them before the next
    call recomputes them.)"""
    rhs(t, x, D, xdot, _run_time(1, D.nq), _run_time(0, D.nq) != 0)
    nlift = 0
    for c in range(D.n_ct):
        nlift += _contact_forces(t, D, c, -1, xdot, False)
    return nlift


@numba.njit(cache=True)
def record(t, x, D, xdot, k, X, XD, W, R):
    """One output point in one compiled call (:func:`diagnostics_pass`), stored in row ``k``
    of X (state), XD (ẋ), W (wheels) and R (contact bodies). Returns the number of wheels
    with a negative normal force."""
    nlift = diagnostics_pass(t, x, D, xdot)
    for i in range(x.shape[0]):
        X[k, i] = x[i]
        XD[k, i] = xdot[i]
    for j in range(D.n_ct):
        for w in range(2):
            for c in range(D.diag_w.shape[2]):
                W[k, j, w, c] = D.diag_w[j, w, c]
        for c in range(D.diag_r.shape[1]):
            R[k, j, c] = D.diag_r[j, c]
    return nlift


@numba.njit(cache=True)
def law_stamp():
    """The stamp of the compiled laws (:data:`raildyn.model.kind_laws.LAW_STAMP`) as frozen in
    this file's cached code: it differs from the current one when numba's cache of this
    file predates the laws (numba keys it to this file only), and then so does the
    dispatcher compiled into the kernel (``TopologySystem`` drops the cache then)."""
    return LAW_STAMP
