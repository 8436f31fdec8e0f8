"""Analytic limits of the linear model (docs/design.md §8)."""

import copy

import numpy as np
import pytest
import scipy.linalg

import raildyn
from raildyn.contact.linear import joly_equivalent_conicity
from raildyn.linear.body_labels import generic_label
from raildyn.linear.modal import state_matrix
from raildyn.model.assembly import assemble
from raildyn.spec.schema import read_toml
from raildyn.spec.train import parse

from ..conftest import EXAMPLES


def _rig(**changes):
    raw = read_toml(EXAMPLES / "wheelset_rig.toml")
    for path, value in changes.items():
        table, key = path.split(".")
        raw[table][key] = value
    return parse(raw)


def _kinematic_frequency(c, V):
    """Kinematic hunting of the Joly wheelset: with all creepages zero, ξy = 0 gives
    (e0/(e0 − r0γ0)) u̇ = V ψ (the roll θ = κu moves the contact point by r0 θ) and ξx = 0 gives
    ψ̇ = −γe V u/(r0 e0), so ω² = V² γe (e0 − r0γ0)/(r0 e0²): Klingel's V√(γe/(r0 e0)) times
    the roll correction √((e0 − r0γ0)/e0)."""
    ge = joly_equivalent_conicity(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    return V / (2 * np.pi) * np.sqrt(ge * (c.e0 - c.r0 * c.gamma0) / (c.r0 * c.e0 ** 2))


@pytest.mark.parametrize("V", [10.0, 30.0])
def test_hunting_tends_to_the_kinematic_solution_when_creep_is_stiff(V):
    base = raildyn.load(EXAMPLES / "wheelset_rig.toml")
    rig = _rig(**{"contact.f11": base.contact.f11 * 1e5, "contact.f22": base.contact.f22 * 1e5})
    m = raildyn.modes(rig, V)
    osc = m.oscillatory()
    f = m.frequencies[osc][np.argmin(np.abs(m.damping_ratios[osc]))]
    assert f == pytest.approx(_kinematic_frequency(rig.contact, V), rel=2e-3)
    # and Klingel's plain formula is off by the roll correction only
    ge = joly_equivalent_conicity(rig.contact.gamma0, rig.contact.e0, rig.contact.r0,
                                  rig.contact.rho_wheel, rig.contact.rho_rail)
    klingel = V / (2 * np.pi) * np.sqrt(ge / (rig.contact.e0 * rig.contact.r0))
    corr = np.sqrt((rig.contact.e0 - rig.contact.r0 * rig.contact.gamma0) / rig.contact.e0)
    assert f / klingel == pytest.approx(corr, rel=2e-3)


def test_solid_wheelset_frequency_grows_with_speed_independent_wheels_do_not():
    """Solid axle: the hunting frequency grows ∝ V at low speed. Independent wheels (f11 = 0):
    no mode's frequency grows with V (thesis §3.6)."""
    solid = raildyn.load(EXAMPLES / "wheelset_rig.toml")
    indep = _rig(**{"rig.wheels": "independent", "contact.f11": 0.0})
    def hunting_f(system, V):
        m = raildyn.modes(system, V)
        osc = m.oscillatory()
        return m.frequencies[osc][np.argmin(np.abs(m.damping_ratios[osc]))]
    assert hunting_f(solid, 20.0) / hunting_f(solid, 5.0) > 3.0
    for V1, V2 in ((5.0, 20.0), (20.0, 80.0)):
        f1 = np.sort(raildyn.modes(indep, V1).frequencies)
        f2 = np.sort(raildyn.modes(indep, V2).frequencies)
        assert np.all(f2 <= 1.5 * f1 + 0.5), (f1, f2)


def _uniform_long_train(n_cars=30):
    raw = copy.deepcopy(read_toml(EXAMPLES / "talgo_like_13.toml"))
    raw["composition"] = [f"intermediate*{n_cars}"]
    raw["suspensions"]["air"]["vertical_damping"] = 0.0
    return parse(raw)


def test_bounce_of_a_uniform_long_train():
    """All articulations up and down together on 2 kz per rodal: ω² ≈ 2 kz N / Σ m_car."""
    train = _uniform_long_train(30)
    m = raildyn.modes(train, 40.0)
    n = train.n_rodales
    z = m.shapes[n:2 * n]
    uniform = np.abs(z.real.sum(axis=0)) / np.maximum(np.abs(z).sum(axis=0), 1e-30)
    i = int(np.argmax(np.where(m.eigenvalues.imag > 0, uniform, 0)))
    kz = train.suspensions[0].vertical_stiffness
    expected = np.sqrt(2 * kz * n / sum(c.mass for c in train.cars)) / (2 * np.pi)
    # the label names the body kind and the cars that carry the motion, e.g. "car bounce
    # (cars 9–22)": the half-sine shape's middle holds most of the energy
    assert generic_label(m.labels[i]) == "car bounce"
    assert m.frequencies[i] == pytest.approx(expected, rel=0.03)
    assert abs(m.eigenvalues[i].real) < 1e-6 * abs(m.eigenvalues[i])   # undamped


@pytest.mark.parametrize("path", ["talgo_like_13.toml", "talgo_like_5.toml",
                                  "wheelset_rig.toml"])
def test_conjugate_modes_are_reported_alike(path):
    """The state matrix is real, so its eigenvalues come in conjugate pairs; what raildyn adds
    to them must respect that: conjugate shapes, the same label and condition number."""
    m = raildyn.modes(raildyn.load(EXAMPLES / path), 55.0)
    lam = m.eigenvalues
    assert lam.size == 2 * m.ndof
    for i in np.flatnonzero(lam.imag > 0):
        j = int(np.argmin(np.abs(lam - lam[i].conj())))
        assert j != i
        np.testing.assert_allclose(m.shapes[:, j], m.shapes[:, i].conj(), atol=1e-8)
        assert m.labels[j] == m.labels[i]
        assert m.condition[j] == pytest.approx(m.condition[i], rel=1e-6)


def test_energy_is_conserved_with_damping_and_creep_off():
    """No dampers, no creep: the only velocity term left is the gyroscopic (skew) coupling,
    which does no work, and K is symmetric, so E = ½q̇ᵀMq̇ + ½qᵀKq is constant along the exact
    solution x(t) = exp(At) x0; all eigenvalues are on the imaginary axis."""
    raw = copy.deepcopy(read_toml(EXAMPLES / "talgo_like_5.toml"))
    for key in ("vertical_damping", "lateral_damping"):
        raw["suspensions"]["air"][key] = 0.0
    for key in ("yaw_damping", "roll_damping", "pitch_damping"):
        raw["intercar_types"]["standard"][key] = 0.0
    for key in ("f22", "f23", "f33"):
        raw["contact"][key] = 0.0
    model = assemble(parse(raw))
    np.testing.assert_allclose(model.K, model.K.T, atol=1e-9 * np.abs(model.K).max())
    V = 60.0
    G = model.damping(V)
    np.testing.assert_allclose(G, -G.T, atol=0)
    A = state_matrix(model, V)
    lam = np.linalg.eigvals(A)
    assert np.abs(lam.real).max() < 1e-7 * np.abs(lam).max()
    n = model.ndof
    rng = np.random.default_rng(1)
    x0 = rng.normal(size=2 * n) * 1e-3
    energy = lambda x: 0.5 * x[n:] @ model.M @ x[n:] + 0.5 * x[:n] @ model.K @ x[:n]
    E0 = energy(x0)
    for t in (0.37, 2.1, 9.4):
        assert energy(scipy.linalg.expm(A * t) @ x0) == pytest.approx(E0, rel=1e-8)


def test_eigenvalue_condition_numbers_are_tisseurs():
    """Perturb M, D, K by a relative ε in random directions: |δλ|/|λ| ≤ κ ε (first order)."""
    train = raildyn.load(EXAMPLES / "talgo_like_5.toml")
    model = assemble(train)
    V = 50.0
    m = raildyn.modes(model, V)
    rng = np.random.default_rng(3)
    eps = 1e-7
    M, D, K = model.M, model.damping(V), model.K
    worst = 0.0
    for _ in range(5):
        dM, dD, dK = (rng.normal(size=M.shape) for _ in range(3))
        Mp = M + eps * np.linalg.norm(M, 2) * dM / np.linalg.norm(dM, 2)
        Dp = D + eps * np.linalg.norm(D, 2) * dD / np.linalg.norm(dD, 2)
        Kp = K + eps * np.linalg.norm(K, 2) * dK / np.linalg.norm(dK, 2)
        n = model.ndof
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(Mp, Kp), -np.linalg.solve(Mp, Dp)]])
        lam_p = np.linalg.eigvals(A)
        for lam, kappa in zip(m.eigenvalues, m.condition):
            d = np.min(np.abs(lam_p - lam)) / abs(lam)
            worst = max(worst, d / (kappa * eps))
    assert worst <= 1.05       # the bound holds
    assert worst > 0.02        # and is not vacuous (κ not grossly overestimated)


def test_critical_speed_is_refined_to_tolerance():
    rig = raildyn.load(EXAMPLES / "wheelset_rig.toml")
    s = raildyn.stability(rig, np.arange(20.0, 150.0, 5.0), tolerance=0.1)
    assert s.status == "critical speed found" and s.unstable_mode == "hunting"
    model = assemble(rig)
    sig = lambda V: np.linalg.eigvals(state_matrix(model, V)).real.max()
    assert sig(s.critical_speed - 0.1) < 0 < sig(s.critical_speed + 0.1)


def test_modes_are_tracked_continuously_across_speed():
    """Tracked columns change smoothly: the step between neighbouring speeds is small compared
    with the distance to the nearest other eigenvalue."""
    s = raildyn.stability(raildyn.load(EXAMPLES / "wheelset_rig.toml"), "5:150:1")
    step = np.abs(np.diff(s.eigenvalues, axis=0))
    gap = np.abs(s.eigenvalues[:, 0] - s.eigenvalues[:, 1:].min(axis=1))[1:]
    assert np.all(step.max(axis=1) < 0.5 * np.abs(s.eigenvalues[1:] - s.eigenvalues[1:, ::-1])
                  .max(axis=1)) or np.all(step.max(axis=1) < 0.5 * gap)


def test_oscillatory_onset_is_reported_beside_an_aperiodic_divergence():
    """The free 13-car set diverges (aperiodically) at every speed; the onset of its snaking
    (first oscillatory mode with σ > 0) is still found and refined to the tolerance. On the rig
    the two notions coincide: hunting is oscillatory."""
    from raildyn.linear.stability import _oscillatory_sigma
    train = raildyn.load(EXAMPLES / "talgo_like_13.toml")
    s = raildyn.stability(train, "10:60:2")
    assert s.critical_speed is None and s.oscillatory_critical_speed is not None
    model = assemble(train)
    osc = lambda V: _oscillatory_sigma(np.linalg.eigvals(state_matrix(model, V)))
    V = s.oscillatory_critical_speed
    assert osc(V - 0.1) < 0 < osc(V + 0.1)
    rig = raildyn.stability(raildyn.load(EXAMPLES / "wheelset_rig.toml"), "20:150:5")
    assert rig.oscillatory_critical_speed == pytest.approx(rig.critical_speed, abs=0.1)


def _synthetic(D0, D1, G):
    """The rig's model with M = I, K = I and damping D(V) = D0 + D1/V + V G (scalars × I):
    its σ(V) = −D(V)/2 is known in closed form."""
    import dataclasses
    base = assemble(raildyn.load(EXAMPLES / "wheelset_rig.toml"))
    eye = np.eye(2)
    return dataclasses.replace(base, M=eye, K=eye, D0=D0 * eye, D1=D1 * eye, G=G * eye)


def test_unstable_at_low_speed_then_stable_then_critical():
    """D(V) = 3 − 10/V − 0.1 V is negative below 3.82 m/s and above 26.18 m/s (roots of
    0.1V² − 3V + 10): unstable at the lowest speed, stable from 3.82, critical at 26.18."""
    s = raildyn.stability(_synthetic(3.0, -10.0, -0.1), np.arange(1.0, 40.0, 0.5))
    assert s.status == "critical speed found"
    assert s.critical_speed == pytest.approx((3 + np.sqrt(5)) / 0.2, abs=0.1)
    assert s.stable_from == pytest.approx(4.0)      # first grid speed past 3.82
    assert "unstable at the lowest speed" in s.message() and "critical speed 26.2" in s.message()
    t = raildyn.stability(_synthetic(3.0, -10.0, 0.0), np.arange(1.0, 40.0, 0.5))
    assert t.status == "unstable at the lowest speed" and t.critical_speed is None
    assert "stable from" in t.message() and "every speed" not in t.message()


def test_bad_tolerance_is_named():
    from raildyn.errors import InputError
    with pytest.raises(InputError, match=r"tolerance: got 0.0; expected a number \[m/s\] > 0"):
        raildyn.stability(raildyn.load(EXAMPLES / "wheelset_rig.toml"), "5:150:5", tolerance=0)


def test_tracking_does_not_depend_on_the_speed_step():
    """The oscillatory modes of the 13-car set (clusters of near-equal eigenvalues from its
    identical cars) are followed alike with 2 m/s and 0.25 m/s steps: at the common speeds the
    tracked columns hold the same eigenvalues."""
    train = raildyn.load(EXAMPLES / "talgo_like_13.toml")
    coarse = raildyn.stability(train, np.arange(10.0, 60.0 + 1e-9, 2.0))
    fine = raildyn.stability(train, np.arange(10.0, 60.0 + 1e-9, 0.25))
    common = fine.eigenvalues[::8]
    np.testing.assert_allclose(fine.speeds[::8], coarse.speeds)
    osc = np.flatnonzero((np.abs(coarse.eigenvalues.imag) > 0.05).all(axis=0))
    assert osc.size > 40
    # columns are matched once at the first speed (same eigenvalues there), then compared
    first = [int(np.argmin(np.abs(common[0] - coarse.eigenvalues[0, m]))) for m in osc]
    np.testing.assert_allclose(common[:, first], coarse.eigenvalues[:, osc], rtol=1e-9,
                               atol=1e-9)
