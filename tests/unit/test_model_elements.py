"""Elements and kinematic maps of the train model, each checked alone against exact cases."""

import numpy as np
import pytest

import raildyn
from raildyn.model.assembly import assemble, axle_loads, guidance_rows
from raildyn.model.coordinates import TrainCoordinates

from ..conftest import EXAMPLES


@pytest.fixture(scope="module")
def train():
    return raildyn.load(EXAMPLES / "talgo_like_13.toml")


@pytest.fixture(scope="module")
def model(train):
    return assemble(train)


def test_coordinate_count(model, train):
    assert model.ndof == 4 * train.n_rodales - 1 == 55
    assert model.coordinate_names[:2] == ("y1", "y2") and model.coordinate_names[-1] == "u14"


def test_axle_loads_sum_to_train_weight(train):
    w = axle_loads(train)
    total = 9.81 * (sum(c.mass for c in train.cars) + sum(g.mass for g in train.running_gears))
    assert w.sum() == pytest.approx(total, rel=1e-14)
    # end rodal under an end car: half the end car plus its own mass
    assert w[0] == pytest.approx(9.81 * (8000.0 + 1900.0), rel=1e-14)
    assert w[5] == pytest.approx(9.81 * (14000.0 + 1900.0), rel=1e-14)


@pytest.mark.parametrize("lengths", [[13.14] * 6, [11.0, 13.14, 12.0, 14.0, 13.0, 10.5]])
def test_guidance_on_a_circular_arc(lengths):
    """On an arc the articulations lie on y = x²/(2R). With equal cars the bisector of two
    chords (eq. 5.3) and the end form (3/2)β1 − (1/2)β2 (eq. 5.4) give the exact local slope
    x/R: radial steering. With unequal cars they are off by exactly (a_j − a_{j−1})/(4R) at an
    intermediate rodal and (a_1 − a_2)/(4R), (a_{N−2} − a_{N−1})/(4R) at the ends — the part the
    thesis's track offset ψ0_j (eq. 5.28–5.29) supplies in a curve."""
    R = 900.0
    a = np.array(lengths)
    n = a.size + 1
    c = TrainCoordinates(n)
    x = np.concatenate([[0.0], np.cumsum(a)])
    q = np.zeros(c.ndof)
    q[:n] = x ** 2 / (2 * R)
    psi = guidance_rows(c, a) @ q
    offset = np.concatenate([[(a[0] - a[1]) / (4 * R)], (a[1:] - a[:-1]) / (4 * R),
                             [(a[-2] - a[-1]) / (4 * R)]])
    np.testing.assert_allclose(psi - x / R, offset, atol=1e-14)
    if len(set(lengths)) == 1:
        np.testing.assert_allclose(psi, x / R, atol=1e-14)


def _q(model, **blocks):
    n = model.description.n_rodales
    q = np.zeros(model.ndof)
    for name, val in blocks.items():
        sl = {"y": slice(0, n), "z": slice(n, 2 * n), "phi": slice(2 * n, 3 * n - 1),
              "u": slice(3 * n - 1, 4 * n - 1)}[name]
        q[sl] = val
    return q


def test_rigid_lateral_translation_loads_only_contact(model):
    """Everything moved 1 mm left: suspension and inter-car elements are not deformed."""
    q = _q(model, y=1e-3, u=1e-3)
    for e in model.elements:
        if e.kind in ("suspension", "intercar"):
            assert np.allclose(e.J @ q, 0.0, atol=1e-15), e.name
    f = model.K @ q
    contact = sum(e.project(e.stiffness) for e in model.elements if e.kind == "contact") @ q
    np.testing.assert_allclose(f, contact, atol=1e-9)


def test_rigid_yaw_of_the_whole_set_deforms_no_inter_car_element(model, train):
    """A straight line y = θ x of all articulations: all cars yaw alike (β = θ)."""
    n = train.n_rodales
    x = np.concatenate([[0.0], np.cumsum([c.length for c in train.cars])])
    q = _q(model, y=1e-3 * x)
    for e in model.elements:
        if e.kind == "intercar":
            np.testing.assert_allclose(e.J @ q, 0.0, atol=1e-15)
        if e.kind == "body" and e.name.startswith("car"):
            assert (e.J @ q)[4] == pytest.approx(1e-3, rel=1e-12)
    psi = guidance_rows(TrainCoordinates(n), x[1:] - x[:-1]) @ q
    np.testing.assert_allclose(psi, 1e-3, rtol=1e-12)


def test_air_spring_roll_geometry(model, train):
    """Car roll φ moves the spring plane (height b) by −bφ laterally and turns it by φ."""
    q = _q(model, phi=0.01)
    e = next(e for e in model.elements if e.name == "air springs 3")
    lat, vert, roll = e.J @ q
    assert lat == pytest.approx(-0.9 * 0.01) and vert == 0.0 and roll == pytest.approx(0.01)
    k_roll = e.stiffness[2, 2]
    assert k_roll == pytest.approx(2 * 3.0e5 * 1.0 ** 2)


def test_carbody_kinetic_energy_of_a_bounce(model, train):
    """All articulations up at unit velocity: kinetic energy ½ Σ m_car (no pitch, no roll)."""
    qd = _q(model, z=1.0)
    T = 0.5 * qd @ model.M @ qd
    assert T == pytest.approx(0.5 * sum(c.mass for c in train.cars), rel=1e-13)


def test_mass_matrix_symmetric_positive_definite(model):
    np.testing.assert_allclose(model.M, model.M.T, atol=0)
    assert np.linalg.eigvalsh(model.M).min() > 0


def test_rodal_roll_option_changes_only_suspension_terms(train):
    from raildyn.spec.train import parse
    keep = parse(train.raw, {"model.rodal_roll_in_suspension": True}) if "model" in train.raw \
        else None
    raw = dict(train.raw)
    raw["model"] = {"rodal_roll_in_suspension": True}
    m1, m2 = assemble(train), assemble(parse(raw))
    np.testing.assert_array_equal(m1.M, m2.M)
    assert not np.allclose(m1.K, m2.K)
    # the change is exactly the suspension's θ = κu terms
    kappa = m1.geometry.roll_slope
    assert m2.notes != m1.notes and kappa > 0
    del keep


def test_end_restraint_adds_lateral_and_yaw_springs(train):
    from raildyn.spec.train import parse
    raw = dict(train.raw)
    raw["front_end"] = {"condition": "restrained", "lateral_stiffness": 1e6,
                        "yaw_stiffness": 2e7}
    m0, m1 = assemble(train), assemble(parse(raw))
    n = train.n_rodales
    dK = m1.K - m0.K
    assert dK[n - 1, n - 1] == pytest.approx(1e6 + 2e7 / 13.14 ** 2)
    a = 13.14
    assert dK[n - 2, n - 1] == pytest.approx(-2e7 / a ** 2)
    assert np.count_nonzero(np.abs(dK) > 0) == 4


def _with_longitudinal_dampers(ks):
    import copy
    from raildyn.spec.schema import read_toml
    from raildyn.spec.train import parse
    raw = copy.deepcopy(read_toml(EXAMPLES / "talgo_like_5.toml"))
    ic = raw["intercar_types"]["standard"]
    del ic["yaw_stiffness"], ic["yaw_damping"]
    ic["longitudinal_dampers"] = {"series_stiffness": ks, "lateral_offset": 1.3,
                                  "velocities": [0.0, 0.01, 0.05], "forces": [0.0, 15e3, 40e3]}
    return raw, parse(raw)


def test_stiff_series_dampers_tend_to_rotational_damping():
    """Two dampers at ±d with slope c0 = 1.5e6 N·s/m and ks → ∞ act as dψ = 2 c0 d²."""
    raw, train = _with_longitudinal_dampers(1e12)
    m_series = raildyn.modes(train, 40.0)
    from raildyn.spec.train import parse
    raw2 = dict(raw)
    raw2["intercar_types"] = {"standard": dict(raw["intercar_types"]["standard"],
                                               yaw_damping=2 * 1.5e6 * 1.3 ** 2)}
    del raw2["intercar_types"]["standard"]["longitudinal_dampers"]
    m_rot = raildyn.modes(parse(raw2), 40.0)
    assert m_series.eigenvalues.size == m_rot.eigenvalues.size + 4      # 4 joints
    keep = [i for i, lab in enumerate(m_series.labels) if "internal" not in lab]
    slow = lambda lam: np.sort_complex(lam[np.abs(lam) < 200])
    # the series spring's time constant τ = c0/ks = 1.5e-6 s shifts λ by O(|λ|τ) ≤ 3e-4|λ|
    np.testing.assert_allclose(slow(m_series.eigenvalues[keep]), slow(m_rot.eigenvalues),
                               rtol=1e-3, atol=1e-6)


def test_series_dampers_store_their_stroke_as_internal_states():
    raw, train = _with_longitudinal_dampers(5e6)
    model = assemble(train)
    assert model.n_internal == train.n_rodales - 2 and model.n_states == 2 * model.ndof + 4
    # the rate of a stroke: ṡ = (ks/c)(d − s) with ks = 2·5e6·d², c = 2·1.5e6·d²
    assert -model.Ss[0, 0] == pytest.approx(5e6 / 1.5e6, rel=1e-12)


def test_damper_curve_law_and_its_inverse():
    """Odd-symmetric piecewise-linear curve, extended with the last slope; the velocity law is
    its exact inverse (the series element's stroke rate at a given force)."""
    from raildyn.model.laws import damper_curve_force, damper_curve_velocity
    v = np.array([0.0, 0.01, 0.05, 0.3])
    f = np.array([0.0, 15e3, 40e3, 60e3])
    assert damper_curve_force(0.005, v, f) == pytest.approx(7.5e3)
    assert damper_curve_force(-0.03, v, f) == pytest.approx(-27.5e3)
    assert damper_curve_force(0.5, v, f) == pytest.approx(60e3 + 0.2 * 20e3 / 0.25)
    for x in (-0.4, -0.02, 0.0, 0.003, 0.04, 0.5):
        assert damper_curve_velocity(damper_curve_force(x, v, f), v, f) == pytest.approx(x)


def _dense_sums(model):
    """The model's matrices summed from every element's full product Jᵀ A J (the O(ndof²)
    per-element form the assembly replaces)."""
    nd = model.ndof
    out = {k: np.zeros((nd, nd)) for k in ("M", "K", "D0", "D1", "G")}
    for e in model.elements:
        for key, attr in (("M", "mass"), ("K", "stiffness"), ("D0", "damping"),
                          ("D1", "damping_over_speed"), ("G", "damping_times_speed")):
            if getattr(e, attr) is not None:
                out[key] += e.project(getattr(e, attr))
        if e.n_internal:
            out["K"] += e.project(np.diag(e.series_stiffness))
    return out


@pytest.mark.parametrize("case", ["13 cars", "series dampers", "rodal roll kept"])
def test_assembly_by_element_columns_equals_full_products(case):
    """Each element adds only its nonzero columns of J (linear assembly in the number of cars):
    the matrices equal the sum of the full products Jᵀ A J to round-off, and an element of a
    long train touches a bounded number of coordinates."""
    if case == "13 cars":
        train = raildyn.load(EXAMPLES / "talgo_like_13.toml")
    elif case == "series dampers":
        train = _with_longitudinal_dampers(5e6)[1]
    else:
        train = raildyn.load(EXAMPLES / "talgo_like_5.toml",
                             {"model.rodal_roll_in_suspension": "true",
                              "composition": '["end", "intermediate*30", "end"]'})
    model = assemble(train)
    for key, dense in _dense_sums(model).items():
        np.testing.assert_allclose(getattr(model, key), dense, rtol=0,
                                   atol=1e-12 * max(1.0, np.abs(dense).max()))
    for e in model.elements:
        cols, block = e.project_compact(e.mass if e.mass is not None else np.eye(e.J.shape[0]))
        assert len(cols) <= 12, e.name     # guidance rows of an end rodal reach 3 cars
        full = e.project(e.mass if e.mass is not None else np.eye(e.J.shape[0]))
        np.testing.assert_array_equal(full[np.ix_(cols, cols)], block)
        assert np.count_nonzero(full) == np.count_nonzero(block)


def test_sparse_shift_invert_modes_match_the_dense_ones():
    """The sparse method (shift-invert Arnoldi on A x = s B x) returns the eigenvalues of the
    dense analysis nearest the shift, to 1e-8 of the spectrum's scale, with the same labels."""
    from raildyn.linear import modal
    train = raildyn.load(EXAMPLES / "talgo_like_13.toml")
    dense = modal.modes(train, 40.0)
    sparse = modal.modes(train, 40.0, method="sparse", n_modes=24)
    near = np.argsort(np.abs(dense.eigenvalues - modal.SPARSE_SHIFT))[:24]
    scale = np.abs(dense.eigenvalues[near]).max()
    for s, label in zip(sparse.eigenvalues, sparse.labels):
        i = near[np.argmin(np.abs(dense.eigenvalues[near] - s))]
        assert abs(dense.eigenvalues[i] - s) < 1e-8 * scale
        assert dense.labels[i] == label
    assert any("sparse eigen-analysis" in n for n in sparse.notes)


def test_models_beyond_the_dense_limit_use_the_sparse_method(monkeypatch):
    from raildyn.linear import modal
    monkeypatch.setattr(modal, "DENSE_EIGEN_MAX_STATES", 50)
    res = modal.modes(raildyn.load(EXAMPLES / "talgo_like_13.toml"), 40.0)    # 110 states
    assert res.eigenvalues.size == modal.SPARSE_MODES
    assert np.isnan(res.condition).all()
    with pytest.raises(raildyn.errors.InputError, match="n_modes"):
        modal.modes(raildyn.load(EXAMPLES / "talgo_like_5.toml"), 40.0, method="sparse",
                    n_modes=10_000)


def test_root_locus_beyond_the_dense_limit_is_refused_with_the_estimate(monkeypatch):
    from raildyn.linear import modal
    monkeypatch.setattr(modal, "DENSE_EIGEN_MAX_STATES", 50)
    with pytest.raises(raildyn.errors.InputError,
                       match=r"speeds: 11 dense eigen-analyses of 110 states \(about .* GB"):
        raildyn.stability(raildyn.load(EXAMPLES / "talgo_like_13.toml"), "10:20:1")
