"""The wheel–rail forces both nonlinear kernels call (raildyn.simulation.wheel_rail), alone.

Checks: the centred symmetric wheelset without creep carries its load equally,
N = Rw / (2 cos γ0) (statics); in flange contact with a saturating creep law the returned
normal forces satisfy the vertical and roll balance (thesis eq. 5.19) with the creep forces
evaluated at them, to the iteration's 1e-14-of-the-load tolerance (amplified by the balance's
conditioning); the generalised forces are the virtual work of X, T, M on Joly's contact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from raildyn.contact.creep import LAW_IDS
from raildyn.simulation.wheel_rail import (contact_generalised_forces, normal_forces,
                                           wheel_contact_state, wheel_creep)

G, NU, MU, ESTAR = 8.0e10, 0.28, 0.4, 1.15e11          # Pa, -, -, Pa
R0, E0 = 0.46, 0.75                                    # m
F11, F22, F23, F33 = 8.0e6, 7.0e6, 1.0e4, 20.0          # N, N, N*m, N*m^2


def _state(mode, law, gam=(0.0, 0.0), rr=(R0, R0), ee=(E0, E0), u=0.0, ud=0.0, psi=0.0,
           yaw_rate=0.0, V=50.0, gamma0=0.05, solid=1):
    wk = np.zeros(32)
    for wi in range(2):
        wheel_contact_state(wk, wi, mode, law, V, ud, 0.0, u, psi, yaw_rate, 0.0, 0.0,
                            gam[wi], rr[wi], ee[wi], 8.0, 2.0, R0, solid, ESTAR, NU, R0, E0,
                            gamma0, 0.0, 0.2)
    return wk


def _solve(wk, Rw, Rt, mode, law, solid=1, law_right=None):
    return normal_forces(wk, Rw, Rt, False, 0.0, 0.0, 0.0, 0.0, mode, law,
                         law if law_right is None else law_right, G, MU, 1.0,
                         F11, F22, F23, F33, solid, 0)


def test_centred_wheelset_without_creep_shares_its_load():
    gamma0 = 0.05
    wk = _state(1, LAW_IDS["none"], gamma0=gamma0)
    NL, NR, *_ = _solve(wk, 1.0e5, 0.0, 1, LAW_IDS["none"])
    assert NL == pytest.approx(1.0e5 / (2.0 * math.cos(gamma0)), rel=1e-12)
    assert NR == pytest.approx(NL, rel=1e-12)


@pytest.mark.parametrize("law", ["shen-hedrick-elkins", "polach", "fastsim"])
def test_flange_contact_normal_forces_satisfy_the_balance(law):
    """Left wheel on its flange (γ 0.9 rad, smaller radius), right on its tread, the wheelset
    yawed and moving laterally: T sin γ is of the order of N cos γ, where a fixed-point
    iteration fails; the Newton solution must balance."""
    lid = LAW_IDS[law]
    wk = _state(0, lid, gam=(0.9, 0.03), rr=(0.47, 0.452), ee=(0.745, 0.755), u=-8e-3,
                ud=0.05, psi=4e-3, yaw_rate=0.02)
    Rw, Rt = 1.1e5, -2.0e4
    NL, NR, _, _, XL, TL, ML, aL, bL, XR, TR, MR, aR, bR = _solve(wk, Rw, Rt, 0, lid)
    assert NL > 0 and NR > 0
    # the balance with the creep forces recomputed at the returned normal forces
    XL2, TL2, *_ = wheel_creep(NL, wk, 0, 0, lid, G, MU, 1.0, F11, F22, F23, F33, 1, 0)
    XR2, TR2, *_ = wheel_creep(NR, wk, 12, 0, lid, G, MU, 1.0, F11, F22, F23, F33, 1, 0)
    assert (TL2, TR2) == (TL, TR)
    cL, sL, cR, sR = wk[3], wk[4], wk[15], wk[16]
    mL = wk[5] * cL - wk[1] * sL
    mR = wk[17] * cR - wk[13] * sR
    lL = wk[5] * sL + wk[1] * cL
    lR = wk[17] * sR + wk[13] * cR
    f1 = NL * cL + NR * cR + TL * sL + TR * sR - Rw
    f2 = NL * mL + NR * mR + TL * lL + TR * lR - Rt
    assert abs(f1) < 1e-9 * Rw and abs(f2) < 1e-9 * Rw
    # the creep force saturates at mu N on the flanging wheel
    assert math.hypot(XL, TL) <= MU * NL * (1 + 1e-12)
    # Hertz semi-axes grow as N^(1/3) from those at 1 N
    assert aL == pytest.approx(wk[9] * NL ** (1 / 3), rel=1e-14)


def test_each_wheel_has_its_own_creep_law_in_the_balance():
    """The flanging wheelset above with the right wheel's creep law off (``"none"``): no creep
    force on the right wheel, the left wheel's from its law at its own normal force, and the
    balance (thesis eq. 5.19) holds with those forces — the Newton iteration's slopes are
    each wheel's."""
    lid, off = LAW_IDS["polach"], LAW_IDS["none"]
    wk = _state(0, lid, gam=(0.9, 0.03), rr=(0.47, 0.452), ee=(0.745, 0.755), u=-8e-3,
                ud=0.05, psi=4e-3, yaw_rate=0.02)
    Rw, Rt = 1.1e5, -2.0e4
    NL, NR, _, _, XL, TL, ML, *_, XR, TR, MR, aR, bR = _solve(wk, Rw, Rt, 0, lid, law_right=off)
    assert NL > 0 and NR > 0
    assert (XR, TR, MR) == (0.0, 0.0, 0.0) and abs(TL) > 1e3
    assert wheel_creep(NL, wk, 0, 0, lid, G, MU, 1.0, F11, F22, F23, F33, 1, 0)[1] == TL
    cL, sL, cR, sR = wk[3], wk[4], wk[15], wk[16]
    f1 = NL * cL + NR * cR + TL * sL - Rw
    f2 = NL * (wk[5] * cL - wk[1] * sL) + NR * (wk[17] * cR - wk[13] * sR) + TL * (
        wk[5] * sL + wk[1] * cL) - Rt
    assert abs(f1) < 1e-9 * Rw and abs(f2) < 1e-9 * Rw
    both = _solve(wk, Rw, Rt, 0, lid)
    assert abs(both[1] - NR) > 1e-3 * NR          # the right wheel's creep force moved N


def test_generalised_forces_on_joly_contact_are_the_virtual_work():
    """Joly's contact: qu = T_L + T_R, qψ = −y_cL X_L + M_L − y_cR X_R + M_R."""
    wk = _state(1, LAW_IDS["kalker-linear"], u=1e-3, ud=0.02, psi=1e-3, yaw_rate=0.01)
    NL, NR, _, _, XL, TL, ML, aL, bL, XR, TR, MR, aR, bR = _solve(
        wk, 1e5, 0.0, 1, LAW_IDS["kalker-linear"])
    diag = np.zeros((1, 2, 12))
    qu, qpsi, nlift = contact_generalised_forces(wk, 1, 0.0, 0.0, 0.0, 0.0, NL, NR, XL, TL, ML,
                                                 aL, bL, XR, TR, MR, aR, bR, 1, diag, 0)
    assert nlift == 0
    assert qu == pytest.approx(TL + TR, rel=1e-14)
    assert qpsi == pytest.approx(-E0 * XL + ML + E0 * XR + MR, rel=1e-12)
    assert TL == pytest.approx(-F22 * wk[7] - F23 * wk[8], rel=1e-14)
    assert diag[0, 0, 2] == NL and diag[0, 1, 8] == TR
