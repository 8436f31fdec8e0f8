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
    kind = dict(zip(res.bodies.names, res.bodies.kinds))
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


def _vehicle_modes():
    """The vehicles builder's examples: a car on two bogies (Cooperrider), a set on Jakobs
    bogies between power cars (TGV-like), the 13-car set between power cars."""
    return [raildyn.modes(raildyn.load(EXAMPLES / f), V) for f, V in (
        ("cooperrider_car.toml", 40.0), ("tgv_like.toml", 80.0),
        ("talgo_like_13_power_heads.toml", 55.0))]


@pytest.fixture(scope="module")
def vehicles():
    return _vehicle_modes()


def test_the_named_bodies_hold_the_dominant_motion(talgo13, car, vehicles):
    """The first phrase of each label is the (kind, motion) with the largest energy share, and
    the bodies it names hold at least PARTICIPATION_FRACTION of that motion's energy (every
    vehicle kind: Talgo set, bogie cars, Jakobs set, power cars)."""
    for res in [talgo13, raildyn.modes(car, 40.0)] + vehicles:
        for i, lab in enumerate(res.labels):
            if "hunting" in lab or lab == "series elements (internal)":
                continue
            groups = _energy_by_group(res, i)
            kind, motion = max(groups, key=groups.get)
            head = generic_label(lab).replace(" (aperiodic)", "").split("+")[0]
            assert head.removeprefix("power ") == f"{kind} {motion}", (lab, kind, motion)
            named = _named(lab.replace(" (aperiodic)", ""), kind)
            held = sum(f for (b, m), f in zip(res.body_energy_keys,
                                                res.body_energy_fractions[:, i])
                       if m == motion and b in named)
            assert held >= PARTICIPATION_FRACTION * groups[(kind, motion)] - 1e-9, lab


def _named(lab, kind, nouns=("car", "bogie", "wheelset", "rodal", "power car")):
    """Bodies a label's first phrase names: 'car 4 …', or its first list '(cars 3–9)',
    '(cars 1, 2, 13)', '(4 cars in 2–13)', '(cars 1–3, power car 1)' (a range: all of it)."""
    single = {n + ("es" if n.endswith("al") else "s"): n for n in nouns}
    m = re.match(rf"^((?:power )?{kind}) (\d+) ", lab)
    if m:
        return {f"{m.group(1)} {m.group(2)}"}
    inner = re.search(r"\(([^)]*)\)", lab).group(1)
    out, noun = set(), None
    for tok in inner.split(", "):
        m = re.match(r"^(?:\d+ )?(\D+?) (?:in )?(\d+)(?:–(\d+))?$", tok)
        if m:
            noun = single.get(m.group(1), m.group(1))
            lo = int(m.group(2))
            hi = int(m.group(3)) if m.group(3) else lo
        else:                                  # a number continuing the list '1, 2, 13'
            lo = hi = int(tok)
        out |= {f"{noun} {n}" for n in range(lo, hi + 1)}
    return out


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
    y = red.row("wheelset 2", "y") @ res.shapes[:, i]
    psi = red.row("wheelset 2", "yaw") @ res.shapes[:, i]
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


def test_vehicle_kinds_labels_are_readable_and_hunting_is_kinematic(vehicles):
    """On the vehicles builder's examples every label is one or two '<bodies> <motion>'
    phrases of at most 80 characters; every 'hunting' mode's most active wheelset rolls
    kinematically (|s y − V ψ| ≤ ½ max(|s y|, |V ψ|)), and the Cooperrider car has one."""
    word = r"(?:power car|car|bogie|wheelset|rodal)"
    phrase = rf"{word}(?: \d+)? {MOTION}(?:\+{MOTION})?(?: \([^)]*\))?"
    pattern = re.compile(rf"^{phrase}(?:\+{phrase})?(?: \(aperiodic\))?$")
    for res, V in zip(vehicles, (40.0, 80.0, 55.0)):
        b = res.bodies
        for i, lab in enumerate(res.labels):
            if lab == "series elements (internal)":     # a damper's stroke (modal.modes)
                continue
            assert pattern.match(lab) and len(lab) <= 80, lab
            if "hunting" not in lab:
                continue
            share = {}          # each wheelset's lateral + yaw share of the kinetic energy
            for (name, m), f in zip(res.body_energy_keys, res.body_energy_fractions[:, i]):
                if name.startswith("wheelset") and m in ("lateral", "yaw"):
                    share[name] = share.get(name, 0.0) + f
            k = b.names.index(max(share, key=share.get))
            s, y, psi = res.eigenvalues[i], b.shapes[k, 0, i], b.shapes[k, 4, i]
            assert abs(s * y - V * psi) <= 0.5 * max(abs(s * y), abs(V * psi)) + 1e-12, lab
    assert any("wheelset" in lab and "hunting" in lab for lab in vehicles[0].labels)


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


def test_cooperrider_mode_unstable_above_its_critical_speed_is_hunting():
    """Just above the Cooperrider car's linear critical speed (108.4 m/s) the unstable
    oscillatory mode (4.7 Hz) is its bogies' hunting: most of its energy is the bogie frames'
    roll and lateral motion (roll 58 %, lateral 30 %), not their yaw, but its wheelsets roll
    kinematically — the label follows the kinematics, not the largest energy share."""
    res = raildyn.modes(raildyn.load(EXAMPLES / "cooperrider_car.toml"), 109.0)
    unstable = [i for i in range(len(res.eigenvalues))
                if res.eigenvalues[i].real > 0 and res.frequencies[i] > 1.0
                and res.eigenvalues[i].imag > 0 and "pitch" not in res.labels[i]]
    assert len(unstable) == 1
    lab = res.labels[unstable[0]]
    assert lab.startswith("wheelset hunting (wheelsets"), lab
