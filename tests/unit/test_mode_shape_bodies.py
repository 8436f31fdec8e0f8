"""Mode shapes drawn as the bodies of the topology in plan and side view
(raildyn.results.bodies, raildyn.plotting.modal): the result's Dataset carries the bodies and
their motion b = T q; the figure has one patch per body per view, displaced by the mode."""

import numpy as np
import pytest
import xarray as xr

import raildyn
from raildyn.model.assembly import assemble
from raildyn.plotting.modal import body_scale
from raildyn.results.bodies import MAX_DRAWN_ROTATION, BodyShapes, outline

from ..conftest import EXAMPLES
from .bogie_car import CAR_LENGTH, H_CAR, SEMI_WHEELBASE, bogie_car_model
from .test_mode_labels_topology import SPREAD_KX


@pytest.fixture(scope="module")
def car():
    model = bogie_car_model(primary_kx=SPREAD_KX)
    return model, raildyn.modes(model, 40.0)


def test_body_shapes_are_T_q_and_survive_netcdf(car, tmp_path):
    model, res = car
    b = res.bodies
    assert b.names == ("car 1", "bogie 1", "bogie 2", "wheelset 1", "wheelset 2",
                       "wheelset 3", "wheelset 4")
    red = model.reduction
    for k, name in enumerate(b.names):
        for d, dof in enumerate(("y", "z", "roll", "pitch", "yaw")):
            row = red.row(name, dof) if (name, dof) in red.index else 0.0
            np.testing.assert_allclose(b.shapes[k, d], row @ res.shapes if np.ndim(row)
                                       else 0.0, atol=1e-14)
    # sizes from the markers: the car's x extent is its length, a bogie's its wheelbase
    assert b.length[0] == pytest.approx(CAR_LENGTH)
    assert b.length[1] == pytest.approx(2 * SEMI_WHEELBASE)
    assert b.height[0] == pytest.approx(H_CAR)
    path = res.to_netcdf(tmp_path / "modes.nc")
    back = BodyShapes.from_dataset(xr.load_dataset(path))
    assert back.names == b.names and back.kinds == b.kinds
    np.testing.assert_allclose(back.shapes, b.shapes, atol=0)
    assert xr.load_dataset(path)["body_x"].attrs["units"] == "m"


def test_figure_has_one_patch_per_body_per_view_displaced_by_the_mode(car):
    """The drawn corner (−L/2, −W/2) of every body in plan view is at y = −W/2 + s·Re(y −
    ψ L/2) and in side view at z = h − D/2 + s·Re(z + χ L/2), with b = T q of the mode and the
    scale s stated in the title."""
    from matplotlib.patches import Polygon
    model, res = car
    fig = res.plot("shapes", n_modes=3)
    axes = fig.axes
    chosen = [i for i in res.oscillatory()]
    chosen = sorted(chosen, key=lambda i: res.damping_ratios[i])[:3]
    red = model.reduction
    b = res.bodies
    for row, i in enumerate(chosen):
        plan, side = axes[2 * row], axes[2 * row + 1]
        scale = body_scale(b, i)
        stated = float(plan.get_title(loc="left").rsplit("motion × ", 1)[1])
        assert stated == pytest.approx(scale, rel=5e-3)          # 3 digits in the title
        for ax, view in ((plan, "plan"), (side, "side")):
            patches = [p for p in ax.patches if isinstance(p, Polygon)]
            assert sorted(p.get_gid() for p in patches) == sorted(b.names)
            for p in patches:
                k = b.names.index(p.get_gid())
                name = b.names[k]
                dof = {d: (red.row(name, d) @ res.shapes[:, i]).real
                       if (name, d) in red.index else 0.0 for d in ("y", "z", "pitch", "yaw")}
                corner = p.get_xy()[0]
                L = b.length[k]
                if view == "plan":
                    expect = -0.5 * b.width[k] + scale * (dof["y"] - 0.5 * L * dof["yaw"])
                else:
                    expect = (b.height[k] - 0.5 * b.depth[k]
                              + scale * (dof["z"] + 0.5 * L * dof["pitch"]))
                assert corner[1] == pytest.approx(expect, rel=1e-12, abs=1e-12)
    # the largest drawn displacement is half the widest body (the stated exaggeration)
    i = chosen[0]
    moved = [np.abs(p.get_xy()[:4] - np.column_stack(outline(
        "plan", b.x[k], b.height[k], b.length[k], b.width[k], np.zeros(5), 0.0))).max()
        for k, p in ((b.names.index(p.get_gid()), p) for p in axes[0].patches)]
    assert max(moved) <= 0.5 * b.width.max() * (1 + 1e-12)
    assert max(moved) > 0.1 * b.width.max()
    # and no drawn pitch or yaw beyond MAX_DRAWN_ROTATION; one of the two limits is reached
    for i in range(len(res.eigenvalues)):
        s = b.scale(i)
        turn = s * np.abs(b.shapes[:, [3, 4], i]).max()
        a = np.abs(b.shapes[:, :, i])
        corner = s * max(np.max(a[:, 0] + a[:, 4] * 0.5 * b.length),
                         np.max(a[:, 4] * 0.5 * b.width),
                         np.max(a[:, 1] + a[:, 3] * 0.5 * b.length),
                         np.max(a[:, 3] * 0.5 * b.depth))
        assert turn <= MAX_DRAWN_ROTATION * (1 + 1e-12)
        assert corner <= 0.5 * b.width.max() * (1 + 1e-12) + 1e-12
        assert (turn == pytest.approx(MAX_DRAWN_ROTATION)
                or corner >= 0.5 * b.width.max() * (1 - 1e-12)
                or np.abs(b.shapes[:, :, i]).max() == 0)


def test_outline_kinematics_match_the_marker_law():
    """outline() moves a corner as the topology moves a marker: d_y = y + ψ p_x in plan,
    d_z = z − χ p_x and d_x = χ p_z in side view."""
    dof = np.array([0.01, 0.02, 0.0, 0.003, 0.004])
    X, Y = outline("plan", 10.0, 1.0, 4.0, 2.0, dof, 1.0)
    assert Y[1] == pytest.approx(-1.0 + 0.01 + 0.004 * 2.0)
    assert X[1] == pytest.approx(12.0 + 0.004 * 1.0)
    X, Z = outline("side", 10.0, 1.0, 4.0, 2.0, dof, 1.0)
    assert Z[1] == pytest.approx(1.0 - 1.0 + 0.02 - 0.003 * 2.0)
    assert X[1] == pytest.approx(12.0 - 0.003 * 1.0)


def test_talgo_set_draws_cars_and_rodales():
    res = raildyn.modes(raildyn.load(EXAMPLES / "talgo_like_5.toml"), 40.0)
    model = assemble(raildyn.load(EXAMPLES / "talgo_like_5.toml"))
    assert res.bodies.names[:5] == tuple(f"car {k}" for k in range(1, 6))
    # a car spans its articulations: length the car's, at mid-car
    car = model.description.cars[0]
    assert res.bodies.length[0] == pytest.approx(car.length)
    assert res.bodies.x[0] == pytest.approx(0.5 * car.length)
    fig = res.plot("shapes", n_modes=2)
    for ax in fig.axes[:4]:
        assert len(ax.patches) == len(res.bodies.names)


def test_rig_keeps_its_drawing():
    """The rig's one wheelset is drawn as its axle at eight phases (lines), not as a box."""
    res = raildyn.modes(raildyn.load(EXAMPLES / "wheelset_rig.toml"), 40.0)
    assert res.bodies is None
    fig = res.plot("shapes", n_modes=1)
    assert fig.axes[0].lines and not fig.axes[0].patches


def test_jakobs_set_between_power_cars_draws_every_body():
    """The TGV-like set (power cars, carbodies on shared Jakobs bogies, wheelsets): one patch
    per body in each view of each mode drawn; bodies in the Dataset with their kinds."""
    res = raildyn.modes(raildyn.load(EXAMPLES / "tgv_like.toml"), 80.0)
    b = res.bodies
    assert {"car", "bogie", "wheelset"} == set(b.kinds)
    assert "power car 1" in b.names
    fig = res.plot("shapes", n_modes=2)
    for ax in fig.axes[:4]:
        assert sorted(p.get_gid() for p in ax.patches) == sorted(b.names)
    ds = res.to_dataset()
    assert ds.sizes["body"] == len(b.names) and ds.sizes["body_dof"] == 5


def test_a_chosen_mode_is_drawn(car):
    """``plot("shapes", modes=[i])`` draws mode i (its label in the title); a wrong index is
    an input error naming ``modes``."""
    from raildyn.errors import InputError
    _, res = car
    i = res.labels.index("bogie 2 yaw")
    fig = res.plot("shapes", modes=[i])
    assert len(fig.axes) == 2
    assert "bogie 2 yaw" in fig.axes[0].get_title(loc="left")
    with pytest.raises(InputError, match="modes"):
        res.plot("shapes", modes=[len(res.eigenvalues)])
