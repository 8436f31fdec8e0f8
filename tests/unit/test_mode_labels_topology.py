"""Mode labels that name the body and its motion (raildyn.linear.body_labels) on the 13-car
Talgo set and on a conventional car on two bogies built here with the topology API."""

import re

import numpy as np
import pytest

import raildyn
from raildyn.contact.linear import joly_equivalent_conicity
from raildyn.linear.body_labels import (PARTICIPATION_FRACTION, body_energy_fractions,
                                        generic_label, label_matches)
from raildyn.linear.modal import kinetic_energy_fractions, label_modes

from ..conftest import EXAMPLES
from .bogie_car import CONTACT, bogie_car_model

# a car whose wheelsets differ in primary longitudinal stiffness, so that each wheelset's and
# each bogie's modes are distinct (identical bogies give degenerate pairs mixed at random)
SPREAD_KX = (2e5, 5e5, 1.2e6, 3e6)
WORD = r"(?:car|bogie|wheelset|rodal)"
MOTION = r"(?:lateral|bounce|roll|pitch|yaw|hunting)"
LABEL = re.compile(rf"^{WORD}(?: \d+)? {MOTION}(?:\+{MOTION})?(?: \([^)]*\))?"
                   rf"(?:\+{WORD}(?: \d+)? {MOTION}(?: \([^)]*\))?)?(?: \(aperiodic\))?$")


@pytest.fixture(scope="module")
def talgo13():
    return raildyn.modes(raildyn.load(EXAMPLES / "talgo_like_13.toml"), 55.0)


@pytest.fixture(scope="module")
def car():
    return bogie_car_model(primary_kx=SPREAD_KX)


def _energy_by_group(res, i):
    kind = {k: k.split(" ")[0] for k, _ in res.body_energy_keys}
    out = {}
    for (b, m), f in zip(res.body_energy_keys, res.body_energy_fractions[:, i]):
        out[(kind[b], m)] = out.get((kind[b], m), 0.0) + f
    return out


def test_body_energy_fractions_sum_to_one_and_add_up_to_the_categories(talgo13, car):
    """Per mode the body shares sum to 1; summed over the bodies of a kind they are the old
    motion categories' shares (same energy, finer split)."""
    for model, res in ((raildyn.model.assembly.assemble(
            raildyn.load(EXAMPLES / "talgo_like_13.toml")), talgo13),
                       (car, raildyn.modes(car, 40.0))):
        keys, frac = body_energy_fractions(model, res.shapes)
        np.testing.assert_allclose(frac.sum(axis=0), 1.0, atol=1e-12)
        assert np.all(frac >= 0.0)
        cats, cfrac = kinetic_energy_fractions(model, res.shapes)
        kinds = {e.name: e.categories for e in model.bodies()}
        summed = np.zeros_like(cfrac)
        for (b, m), row in zip(keys, frac):
            cat = next(c for c in kinds[b] if c.rsplit(" ", 1)[-1] == m)
            summed[cats.index(cat)] += row
        np.testing.assert_allclose(summed, cfrac, atol=1e-12)
        np.testing.assert_allclose(res.body_energy_fractions, frac, atol=1e-12)


def test_13_car_labels_are_readable_and_name_the_bodies(talgo13):
    """Every label of the 13-car set is one or two '<body> <motion>' phrases, at most 60
    characters; the free set's aperiodic divergence (σ > 0, docs/findings.md: the free
    leading end) is the leading car's lateral motion, car 13 (the front one)."""
    for lab in talgo13.labels:
        assert LABEL.match(lab), lab
        assert len(lab) <= 60, lab
    div = [i for i, s in enumerate(talgo13.eigenvalues) if s.real > 0 and abs(s.imag) < 1e-9]
    assert div
    assert {talgo13.labels[i] for i in div} == {"car 13 lateral (aperiodic)"}
    i = div[0]
    shares = {b: f for (b, m), f in zip(talgo13.body_energy_keys,
                                         talgo13.body_energy_fractions[:, i]) if m == "lateral"}
    assert max(shares, key=shares.get) == "car 13"


def test_the_named_bodies_hold_the_dominant_motion(talgo13, car):
    """The first phrase of each label is the (kind, motion) with the largest energy share, and
    the bodies it names hold at least PARTICIPATION_FRACTION of that motion's energy."""
    for res in (talgo13, raildyn.modes(car, 40.0)):
        for i, lab in enumerate(res.labels):
            if "hunting" in lab:
                continue
            groups = _energy_by_group(res, i)
            kind, motion = max(groups, key=groups.get)
            head = generic_label(lab).replace(" (aperiodic)", "").split("+")[0]
            assert head == f"{kind} {motion}", (lab, kind, motion)
            named = _named(lab.replace(" (aperiodic)", ""), kind)
            held = sum(f for (b, m), f in zip(res.body_energy_keys,
                                                res.body_energy_fractions[:, i])
                       if m == motion and b in named)
            assert held >= PARTICIPATION_FRACTION * groups[(kind, motion)] - 1e-9, lab


def _named(lab, kind):
    """Bodies a label's first phrase names: 'car 4 …', or its first list '(cars 3–9)',
    '(cars 1, 2, 13)', '(4 cars in 2–13)' (all of the range: a superset)."""
    m = re.match(rf"^{kind} (\d+) ", lab)
    if m:
        return {f"{kind} {m.group(1)}"}
    inner = re.search(r"\((?:\d+ )?\w+ (?:in )?([\d–, ]+)\)", lab).group(1)
    if "–" in inner:
        lo, hi = (int(v) for v in inner.split("–"))
        return {f"{kind} {n}" for n in range(lo, hi + 1)}
    return {f"{kind} {int(n)}" for n in inner.split(",")}


def test_bogie_yaw_mode_is_labelled_bogie_2_yaw(car):
    """The mode whose energy is mostly in bogie 2's yaw (its yaw on the primary suspension,
    ~18 Hz) is 'bogie 2 yaw'; a shape that moves bogie 2's yaw alone is labelled so too."""
    res = raildyn.modes(car, 40.0)
    idx = [i for i in res.oscillatory() if res.frequencies[i] > 1.0]
    key = res.body_energy_keys.index(("bogie 2", "yaw"))
    i = max(idx, key=lambda k: res.body_energy_fractions[key, k])
    assert res.body_energy_fractions[key, i] > 0.6
    assert res.labels[i] == "bogie 2 yaw"
    q = np.zeros((car.ndof, 1), complex)
    q[car.coordinate_names.index("bogie 2 yaw"), 0] = 1.0
    assert label_modes(car, np.array([-1.0 + 30j]), q) == ["bogie 2 yaw"]


def test_solid_wheelset_kinematic_mode_is_wheelset_hunting(car):
    """At 40 m/s the least-damped oscillatory mode of wheelset 2 (the softest-held in yaw but
    one) is 'wheelset 2 hunting': lateral and yaw in the kinematic relation ψ ≈ (s/V) y, at a
    frequency below Klingel's kinematic one (the primary yaw stiffness and the finite creep
    coefficients lower it) and above half of it."""
    V = 40.0
    res = raildyn.modes(car, V)
    hunting = [i for i, lab in enumerate(res.labels) if lab == "wheelset 2 hunting"]
    assert hunting
    i = hunting[0]
    red = car.reduction
    y = red.T[red.index[("wheelset 2", "y")]] @ res.shapes[:, i]
    psi = red.T[red.index[("wheelset 2", "yaw")]] @ res.shapes[:, i]
    s = res.eigenvalues[i]
    assert abs(s * y - V * psi) < 0.5 * abs(V * psi)
    c = CONTACT
    ge = joly_equivalent_conicity(c.gamma0, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    kinematic = V / (2 * np.pi) * np.sqrt(ge * (c.e0 - c.r0 * c.gamma0) / (c.r0 * c.e0 ** 2))
    assert 0.5 * kinematic < res.frequencies[i] < kinematic
    # the same lateral motion with the yaw of the opposite phase is no kinematic motion
    q = np.zeros((car.ndof, 1), complex)
    q[car.coordinate_names.index("wheelset 2 y"), 0] = 1.0
    q[car.coordinate_names.index("wheelset 2 yaw"), 0] = s / V
    assert label_modes(car, np.array([s]), q, speed=V) == ["wheelset 2 hunting"]
    q[car.coordinate_names.index("wheelset 2 yaw"), 0] = -s / V
    assert label_modes(car, np.array([s]), q, speed=V)[0] != "wheelset 2 hunting"
    assert label_modes(car, np.array([s]), q)[0] != "wheelset 2 hunting"   # phase test


def test_conjugate_modes_share_labels(car):
    res = raildyn.modes(car, 40.0)
    for i in np.flatnonzero(res.eigenvalues.imag > 0):
        j = int(np.argmin(np.abs(res.eigenvalues - res.eigenvalues[i].conj())))
        assert res.labels[j] == res.labels[i]


def test_rig_keeps_its_labels():
    """The rig (one wheelset on a frame, a topology too) keeps its labels: 'hunting' for its
    kinematic mode, no body shares."""
    m = raildyn.modes(raildyn.load(EXAMPLES / "wheelset_rig.toml"), 60.0)
    assert "hunting" in m.labels
    assert m.body_energy_fractions is None


def test_label_matches_the_motion_without_body_numbers():
    assert label_matches("car lateral", "car 4 lateral")
    assert label_matches("car lateral", "car lateral (cars 3–9)")
    assert label_matches("Car Lateral", "car 4 lateral+bogie 1 yaw")
    assert label_matches("bogie yaw", "car 4 lateral+bogie 1 yaw")
    assert not label_matches("car yaw", "car 4 lateral+bogie 1 yaw")
    assert label_matches("aperiodic", "car 13 lateral (aperiodic)")
    assert generic_label("car yaw (4 cars in 2–13)+rodal 14 lateral") == "car yaw+rodal lateral"
