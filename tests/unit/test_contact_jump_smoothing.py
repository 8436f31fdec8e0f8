"""Regularised contact-point jumps (raildyn.contact.geometry.smooth_contact_jumps).

S1002 on UIC60 1:40, gauge 1435 mm, r0 = 0.43 m (the simulation's set-up): rigid jumps at
|u| ≈ 0.225, 4.875 and 6.275 mm (the last the tread/flange-root -> flange jump, contact angle
0.59 -> 1.22 rad within one 0.05 mm step, Γw′ 0.4 -> 8.3).
"""

import numpy as np
import pytest

from raildyn.contact.geometry import SMOOTHED, compute_contact_table, smooth_contact_jumps
from raildyn.errors import InputError

SETUP = dict(gauge=1.435, r0_left=0.43, flange_back=1.36, inclination="1/40", u_max=0.008)
L = 2e-4


@pytest.fixture(scope="module")
def tables():
    rigid = compute_contact_table("S1002", "UIC60", **SETUP)
    smooth = compute_contact_table("S1002", "UIC60", jump_smoothing=L, **SETUP)
    return rigid, smooth


def test_off_by_default(tables):
    rigid, _ = tables
    assert rigid.attrs["jump_smoothing"] == 0.0
    zero = compute_contact_table("S1002", "UIC60", jump_smoothing=0.0, **SETUP)
    for k, v in rigid.data.items():
        np.testing.assert_array_equal(zero.data[k], v)
    # a width of one grid step barely touches the flange jump (the band of width L around
    # the kink reaches at most one node): < 1 % of the 0.63 rad jump
    i = int(np.argmin(np.abs(rigid.u - 6.275e-3)))
    narrow = compute_contact_table("S1002", "UIC60", jump_smoothing=5e-5, **SETUP)
    np.testing.assert_allclose(narrow.data["contact_angle_left"][i - 3:i + 4],
                               rigid.data["contact_angle_left"][i - 3:i + 4], atol=6e-3)


def test_flange_jump_is_spread_and_continuous(tables):
    rigid, smooth = tables
    du = rigid.u[1] - rigid.u[0]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        g0 = rigid.data[f"contact_angle_{side}"]
        g = smooth.data[f"contact_angle_{side}"]
        jump = np.max(np.abs(np.diff(g0)))
        assert jump > 0.6                                  # the rigid flange jump
        # spread over L = 4 grid steps with a smoothstep (peak slope 1.5/L): no step of the
        # smoothed table above 1.5 du/L of the jump plus the branches' own slopes (+25 %)
        assert np.max(np.abs(np.diff(g))) < 1.25 * 1.5 * du / L * jump
        # the Akima spline of the smoothed table has no slope above 2.5 jump/L (rigid table:
        # jump/du and more at the knot)
        uu = sign * np.linspace(6.1e-3, 6.5e-3, 4001)
        assert np.max(np.abs(smooth(uu, f"contact_angle_{side}", 1))) < 2.5 * jump / L
        assert np.max(np.abs(rigid(uu, f"contact_angle_{side}", 1))) > 0.9 * jump / du
        # values stay between the two branches
        win = (sign * rigid.u > 6.1e-3) & (sign * rigid.u < 6.45e-3)
        assert g0[win].min() - 1e-12 <= g[win].min() and g[win].max() <= g0[win].max() + 1e-12


def test_constraint_slope_monotone_and_lift_bounded(tables):
    """Γw′ passes monotonically from branch to branch (no dip that would pull the wheelset
    into the flange); Γw lies above the rigid max(w_A, w_B) by at most (3/32) ΔΓw′ L."""
    rigid, smooth = tables
    uu = np.linspace(6.1e-3, 6.35e-3, 2501)        # the blended window and its neighbours
    dw = smooth(uu, "w", 1)
    # the Akima spline's slope wiggles by < 1e-5 of its rise (the rigid one by 1e-5 too)
    assert np.all(np.diff(dw) > -1e-5 * (dw.max() - dw.min()))
    dw0 = rigid.data["w"]
    u = rigid.u
    win = (u > 6.1e-3) & (u < 6.4e-3)
    assert np.all(np.diff(np.diff(smooth.data["w"][win])) > 0)   # table slopes rise
    i = int(np.argmin(np.abs(u - 6.25e-3)))
    lift = smooth.data["w"] - dw0
    slope_a = (dw0[i] - dw0[i - 1]) / (u[1] - u[0])
    slope_b = (dw0[i + 3] - dw0[i + 2]) / (u[1] - u[0])
    assert lift.min() >= -1e-12
    assert lift.max() <= 3 / 32 * (slope_b - slope_a) * L * 1.05
    assert lift.max() > 0.02e-3                           # the kink is really rounded
    # consistent Δr and curvature_x = cos γ / r
    np.testing.assert_allclose(smooth.data["delta_r"], smooth.data["rolling_radius_left"]
                               - smooth.data["rolling_radius_right"], atol=1e-15)
    np.testing.assert_allclose(smooth.data["curvature_x_left"],
                               np.cos(smooth.data["contact_angle_left"])
                               / smooth.data["rolling_radius_left"], rtol=1e-12)
    assert np.all(smooth.data["curvature_y_left"] > 0)


def test_table_unchanged_away_from_jumps(tables):
    rigid, smooth = tables
    u, du = rigid.u, rigid.u[1] - rigid.u[0]
    jumps = rigid.jumps()["left"] + rigid.jumps()["right"]
    assert len(jumps) == 6
    far = np.min(np.abs(u[:, None] - np.array(jumps)[None, :]), axis=1) > 0.5 * L + du
    for k in SMOOTHED:
        np.testing.assert_array_equal(smooth.data[k][far], rigid.data[k][far])
        assert np.any(smooth.data[k][~far] != rigid.data[k][~far]) or k.startswith("rail")
    # rigid flags, jumps and two-point contacts kept
    for k in ("flange_contact_left", "two_point_contact_right", "secondary_gap_left"):
        np.testing.assert_array_equal(smooth.data[k], rigid.data[k])
    assert smooth.jumps() == rigid.jumps()
    assert smooth.two_point_contact() == rigid.two_point_contact()
    assert smooth.flange_contact_onset() == rigid.flange_contact_onset()


def test_input_errors(tables):
    rigid, _ = tables
    for bad in (-1e-4, float("nan"), 3e-3):
        with pytest.raises(InputError, match="jump_smoothing"):
            compute_contact_table("S1002", "UIC60", jump_smoothing=bad, **SETUP)
    # the ±0.225 mm tread jumps are 0.45 mm apart: a 1 mm transition would merge them
    with pytest.raises(InputError, match="overlap"):
        smooth_contact_jumps(rigid.u, rigid.data, 1e-3, rigid.attrs["jump_threshold"])


def test_two_jumps_of_one_wheel_within_the_band_are_one_transfer():
    """r0 = 0.46 m: the flange-root jump splits into two 0.05 mm apart (u = −6.275 and
    −6.225 mm, one wheel). A 0.1 mm band cannot hold both transitions: the load passes from
    the branch before the first to the branch after the second over one band. Γw stays
    continuous with its slope between the two branches' (no step), and the table is the
    rigid one outside the band."""
    setup = dict(SETUP, r0_left=0.46)
    rigid = compute_contact_table("S1002", "UIC60", **setup)
    smooth = compute_contact_table("S1002", "UIC60", jump_smoothing=1e-4, **setup)
    u, w, w0 = smooth.u, smooth.data["w"], rigid.data["w"]
    band = (u > -6.45e-3) & (u < -6.05e-3)
    slope = np.diff(w) / np.diff(u)
    s0 = np.diff(w0) / np.diff(u)
    inside = band[1:] & band[:-1]
    near = (u > -7.0e-3) & (u < -5.5e-3)           # no other jump there
    assert np.all(np.abs(w - w0)[near & ~band] == 0.0)
    # the slope runs between the branches' without the rigid table's step at either jump
    assert np.max(np.abs(np.diff(slope[inside]))) < 0.7 * np.max(np.abs(np.diff(s0[inside])))
    assert np.max(np.abs(w - w0)[band]) < 1e-4               # below 0.1 mm, as for one jump
