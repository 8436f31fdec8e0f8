"""DYTSI's elastic normal-force law of a one-point contact table (not on the kernels).

DYTSI (DYnamics Train SImulator, Technical University of Denmark) keeps the wheelset's
vertical displacement z and roll φ free and gives each wheel's normal force from the change
of its penetration against the table's state at the same lateral displacement y
(``docs/findings.md``, "Cooperrider car on DYTSI's table"; the table's columns in
:mod:`raildyn.contact.external`):

    N = N0 (1 + Δq/q0)^{3/2}   (N = 0 where 1 + Δq/q0 <= 0),

Hertz's force–approach law (N ∝ q^{3/2}, Johnson, *Contact Mechanics*, 1985, §4.2) scaled to
the table's N0 at its penetration q0, with the penetration change of the left wheel (table
values δ, a_w, r at +y)

    y_r = (r − a_w tan φ) sin φ + a_w / cos φ + y,
    Δq = −(y_r − y − a_w − φ r) sin(δ + φ) + (−z − φ a_w) cos(δ + φ),

and of the right wheel (table values at −y)

    y_r = −(r + a_w tan φ) sin φ + a_w / cos φ − y,
    Δq = (−y_r − y + a_w − φ r) sin(δ − φ) + (−z + φ a_w) cos(δ − φ).

At z = φ = 0 the penetration is the table's at every y (Δq = 0): z and φ are DYTSI's elastic
deviations from the table's state, not a rigid rise and roll. The kernels keep the rigid
contact instead (normal forces as multipliers, :mod:`raildyn.contact.external` derives the
rise and roll); these functions serve the comparison of the two.
"""

from __future__ import annotations

import math

__all__ = ["dytsi_penetration_change", "elastic_normal_force"]


def dytsi_penetration_change(side: str, y: float, z: float, phi: float, contact_angle: float,
                             wheel_contact_lateral: float, rolling_radius: float) -> float:
    """Change of a wheel's penetration Δq [m] (positive deeper) from the wheelset's z and φ.

    Parameters
    ----------
    side : {"left", "right"}
    y : float
        Wheelset lateral displacement [m] (positive to the left).
    z : float
        Wheelset vertical displacement [m] from the table's state (up positive).
    phi : float
        Wheelset roll φ [rad] from the table's state (positive raises the left wheel).
    contact_angle, wheel_contact_lateral, rolling_radius : float
        The table's δ [rad], a_w [m] and r [m] of this wheel (left at +y, right at −y).

    Returns
    -------
    float
        Δq [m], DYTSI's expression (module docstring).
    """
    d, aw, r = float(contact_angle), float(wheel_contact_lateral), float(rolling_radius)
    if side == "left":
        yr = (r - aw * math.tan(phi)) * math.sin(phi) + aw / math.cos(phi) + y
        return -(yr - y - aw - phi * r) * math.sin(d + phi) + (-z - phi * aw) * math.cos(d + phi)
    if side == "right":
        yr = -(r + aw * math.tan(phi)) * math.sin(phi) + aw / math.cos(phi) - y
        return (-yr - y + aw - phi * r) * math.sin(d - phi) + (-z + phi * aw) * math.cos(d - phi)
    from ..errors import InputError
    raise InputError("side", f"got {side!r}; expected 'left' or 'right'")


def elastic_normal_force(normal_force_0: float, penetration_0: float,
                         penetration_change: float) -> float:
    """Normal force N = N0 (1 + Δq/q0)^{3/2} [N] (0 where the wheel has left the rail).

    Parameters
    ----------
    normal_force_0 : float
        N0 [N], the table's normal force at its penetration q0.
    penetration_0 : float
        q0 [m] > 0.
    penetration_change : float
        Δq [m] (:func:`dytsi_penetration_change`).

    Returns
    -------
    float
        N [N]; dN/dΔq = 1.5 N0/q0 at Δq = 0 (the contact's normal stiffness).
    """
    s = 1.0 + float(penetration_change) / float(penetration_0)
    return float(normal_force_0) * s ** 1.5 if s > 0.0 else 0.0
