"""The linear contact data of a tabulated contact geometry (another tool's table).

raildyn's linear model takes Joly's geometry (γ0, ρ, ρ', thesis eq. 3.4–3.6) and Kalker's
coefficients per wheel (:mod:`raildyn.contact.linear`). For a table computed by another code
(:mod:`raildyn.contact.external`) :func:`linear_contact_from_table` finds the Joly parameters
with the same first-order behaviour at the centred position:

* r0 = r(0), e0 = a_w(0) (lateral position of the contact point), γ0 = δ(0);
* the equivalent conicity of the linearisation, γe = ½ dΔr/du at u = 0 (Δr = r_L − r_R);
* the slope of the contact angle dδ/du at u = 0, which Joly's geometry gives as γe/(ρ γ0):
  ρ = γe / (γ0 dδ/du);
* ρ' from Joly's γe = ρ γ0/(ρ − ρ') · (e0 + ρ' γ0)/(e0 − r0 γ0) (eq. 3.6) solved for ρ':
  with A = γe (e0 − r0 γ0)/(ρ γ0), ρ' = (A ρ − e0)/(γ0 + A).

Kalker's coefficients per wheel follow the table's own contact at u = 0, without a correction
factor (as DYTSI uses them): f11 = a b G C11, f22 = a b G C22, f23 = (ab)^{3/2} G C23, and
f33 = (ab)² G C33 with C33 (not in a DYTSI table) from raildyn's Kalker table at the table's
a/b (:func:`raildyn.contact.kalker.kalker_coefficients`).
"""

from __future__ import annotations

from ..spec.schema import check_number
from .kalker import kalker_coefficients

__all__ = ["linear_contact_from_table"]


def linear_contact_from_table(table, shear_modulus: float, poisson_ratio: float) -> dict:
    """The ``[contact]`` values of the linear model matching a contact table at u = 0.

    Parameters
    ----------
    table : raildyn.contact.external.ExternalContactTable
    shear_modulus : float
        G [Pa] of the creep coefficients (the table's tool's value, e.g. DYTSI's 1.4384e11).
    poisson_ratio : float
        ν [-] for C33 from raildyn's Kalker table.

    Returns
    -------
    dict
        r0, e0 [m], gamma0 [rad], rho_wheel, rho_rail [m], f11, f22 [N], f23 [N·m],
        f33 [N·m²], and for reference equivalent_conicity [-] and contact_angle_slope [rad/m].
    """
    G = check_number("shear_modulus", shear_modulus, "Pa", minimum=0.0, strict=True)
    r0 = float(table(0.0, "rolling_radius"))
    e0 = float(table(0.0, "wheel_contact_lateral"))
    g0 = float(table(0.0, "contact_angle"))
    ge = float(table(0.0, "rolling_radius", derivative=1))     # ½ dΔr/du, Δr = r(u) − r(−u)
    dg = float(table(0.0, "contact_angle", derivative=1))
    rho = ge / (g0 * dg)
    A = ge * (e0 - r0 * g0) / (rho * g0)
    rho_rail = (A * rho - e0) / (g0 + A)
    a, b = float(table(0.0, "semi_axis_a")), float(table(0.0, "semi_axis_b"))
    ab = a * b
    c33 = kalker_coefficients(a / b, poisson_ratio)[3]
    return dict(r0=r0, e0=e0, gamma0=g0, rho_wheel=rho, rho_rail=rho_rail,
                f11=ab * G * float(table(0.0, "c11")), f22=ab * G * float(table(0.0, "c22")),
                f23=ab ** 1.5 * G * float(table(0.0, "c23")), f33=ab ** 2 * G * c33,
                equivalent_conicity=ge, contact_angle_slope=dg)
