"""Mode labels that name the body and its motion, for models built from a topology
(``docs/architecture.md``, "Topology"; ``docs/design.md`` §7.2).

Each mode's kinetic energy ``T = ½ Σ_b Σ_d m_bd |v_bd|²`` (v the body degree-of-freedom
velocities of the mode, b = T q; m_bd the body's mass or principal inertia) is split by body
and by motion (``lateral``, ``bounce``, ``roll``, ``pitch``, ``yaw``: the motion categories
of the body elements, :class:`raildyn.model.topology.Body`). The label names the dominant
motion of one body kind, the bodies that carry it, and a second motion when it holds at least
``SECOND_LABEL_FRACTION`` of the energy::

    car 4 lateral                 one body holds most of that motion's energy
    bogie 2 yaw
    car 4 lateral+roll            a second motion of the same bodies
    car 4 lateral+bogie 1 yaw     a second motion of other bodies
    car yaw+lateral (cars 9–13)   two motions of bodies of one kind
    car lateral (cars 3–9)        spread over bodies 3 to 9 (or most of them)
    car pitch (cars 1, 2, 13)     a few bodies apart
    car yaw (4 cars in 2–13)      spread thinly over a range
    car lateral (cars 1–6, power car 1)   bodies of one kind with different names
    wheelset 2 hunting            an oscillatory mode of the running gear's lateral plane
                                  (lateral, roll, yaw) in which a solid wheelset rolls
                                  kinematically (ẏ ≈ V ψ)

The bodies named are the fewest that hold ``PARTICIPATION_FRACTION`` of the motion's energy
(and those with as large a share as they).
``" (aperiodic)"`` marks a non-oscillatory mode, as for every model.
"""

from __future__ import annotations

import re
from functools import lru_cache

import numpy as np

__all__ = ["body_energy_fractions", "grouped_energy_fractions", "topology_labels", "describe", "label_matches",
           "generic_label", "PARTICIPATION_FRACTION", "HUNTING_ENERGY", "KINEMATIC_PHASE",
           "KINEMATIC_CREEPAGE", "HUNTING_MAX_DAMPING", "SPAN_FILL", "RUNNING_GEAR_KINDS"]

#: The bodies a label names hold at least this share of the energy of their motion.
PARTICIPATION_FRACTION = 0.75
#: A hunting mode has at least this share of its kinetic energy in the running gear's lateral
#: plane (wheelsets, rodals, bogie frames: lateral, roll and yaw; a bogie frame rolls with its
#: lateral motion on the primary suspension).
HUNTING_ENERGY = 0.5
LATERAL_PLANE = ("lateral", "roll", "yaw")
#: ... and its most active solid wheelset's yaw is within this phase [rad] of the kinematic
#: motion ψ = (s/V) y (30°) when the speed is not known…
KINEMATIC_PHASE = np.pi / 6
#: … or its lateral creepage (s y − V ψ) is at most this share of the larger term.
KINEMATIC_CREEPAGE = 0.5
#: A hunting mode oscillates: damping ratio below this [-] (at 0.5 an oscillation decays by
#: e^(−2πζ/√(1−ζ²)) ≈ 1/38 per cycle; more damped modes are labelled by their energy).
HUNTING_MAX_DAMPING = 0.5
#: Bodies with gaps between them are named by their range when they fill at least this share
#: of it (the gaps are the nodes of a standing wave along the train).
SPAN_FILL = 0.5
#: Body kinds that are running gear (their lateral + yaw motion can be a hunting mode).
RUNNING_GEAR_KINDS = ("wheelset", "rodal", "bogie")

_NUMBERED = re.compile(r"^(.*\S)\s+(\d+)$")


def body_energy_fractions(model, shapes: np.ndarray, motions=None
                          ) -> tuple[list[tuple[str, str]], np.ndarray]:
    """Share of each body's motion in the kinetic energy of each mode.

    Parameters
    ----------
    model : Model
        A linear model (``model.reduction`` not needed: the body elements carry the motions).
    shapes : ndarray of complex (ndof, n_modes)
        Mode shapes q (or their velocities: the shares are the same).
    motions : ndarray, optional
        ``model.body_rows[0] @ shapes`` when the caller has it already.

    Returns
    -------
    keys : list of (body name, motion)
        Motion is the body element's category without its kind (``"lateral"``, ``"yaw"``…);
        a body's local coordinates of one category add up (a rodal's roll follows its lateral
        displacement through the contact: both are ``"lateral"``).
    fractions : ndarray (len(keys), n_modes)
        ½ m |v|² of each key over the mode's total [-]; each column sums to 1.
    """
    return grouped_energy_fractions(
        model, shapes, lambda e, li: (e.name, _motion(e.categories[li])), motions)


def grouped_energy_fractions(model, shapes: np.ndarray, key_of, motions=None
                             ) -> tuple[list, np.ndarray]:
    """Share of each group of the body elements' local coordinates in the kinetic energy of
    each mode: ``key_of(element, local index)`` names a coordinate's group (keys in order of
    first appearance); ½ m |v|² summed per group over the mode's total [-] (each column sums
    to 1). ``motions``: ``model.body_rows[0] @ shapes`` when the caller has it already."""
    J, mass, owners = model.body_rows
    keys: list = []
    where: dict = {}
    row_key = np.empty(len(owners), dtype=np.int64)
    for r, (e, li) in enumerate(owners):
        key = key_of(e, li)
        if key not in where:
            where[key] = len(keys)
            keys.append(key)
        row_key[r] = where[key]
    energy = np.zeros((len(keys), shapes.shape[1]))
    # one product for every body and mode; a key sums its local coordinates' ½ m |v|² (×2)
    v = J @ shapes if motions is None else motions
    np.add.at(energy, row_key, mass[:, None] * np.abs(v) ** 2)
    total = energy.sum(axis=0)
    total[total == 0] = 1.0
    return keys, energy / total


def _motion(category: str) -> str:
    """``"car lateral"`` → ``"lateral"``; ``"power car yaw"`` → ``"yaw"``."""
    return category.rsplit(" ", 1)[-1]


def _plural(noun: str) -> str:
    if noun.endswith("al"):              # rodal → rodales (the thesis's word)
        return noun + "es"
    if noun.endswith("y") and not noun.endswith(("ay", "ey", "oy")):
        return noun[:-1] + "ies"
    return noun + "s"


def describe(bodies: list[str], motion: str, kind: str) -> str:
    """Words for ``motion`` of ``bodies`` (names of one kind, largest share first):
    ``"car 4 lateral"``, ``"car lateral (cars 3–9)"``, ``"car lateral (cars 1–6, power car
    1)"`` (bodies of one kind named with different words)."""
    if len(bodies) == 1:
        return f"{bodies[0]} {motion}"
    numbered: dict[str, list[int]] = {}
    others = []
    for b in bodies:
        parsed = _parse_name(b)
        if parsed is not None:
            numbered.setdefault(parsed[0], []).append(parsed[1])
        else:
            others.append(b)
    if len(numbered) == 1 and not others:
        noun, nums = next(iter(numbered.items()))
        return f"{noun} {motion} ({_numbers(noun, nums)})"
    parts = [_numbers(noun, nums) for noun, nums in numbered.items()] + others
    if len(parts) <= 3:
        return f"{kind} {motion} ({', '.join(parts)})"
    return f"{kind} {motion} ({len(bodies)} bodies)"


@lru_cache(maxsize=4096)
def _parse_name(name: str) -> tuple[str, int] | None:
    """``"car 4"`` → ``("car", 4)``; None for a name without a number (a pure function of
    the name: remembered, a label asks for the same few names again and again)."""
    m = _NUMBERED.match(name)
    return (m.group(1), int(m.group(2))) if m else None


def _numbers(noun: str, nums: list[int]) -> str:
    """``"car 4"``, ``"cars 3–9"`` (a range, or most of it), ``"cars 1, 2, 13"``, ``"4 cars
    in 2–13"``."""
    nums = sorted(nums)
    if len(nums) == 1:
        return f"{noun} {nums[0]}"
    span = nums[-1] - nums[0] + 1
    if span == len(nums) or (len(nums) > 3 and len(nums) >= SPAN_FILL * span):
        return f"{_plural(noun)} {nums[0]}–{nums[-1]}"
    if len(nums) <= 3:
        return f"{_plural(noun)} {', '.join(map(str, nums))}"
    return f"{len(nums)} {_plural(noun)} in {nums[0]}–{nums[-1]}"


def _participants(shares: dict[str, float]) -> list[str]:
    """The fewest bodies (largest share first) holding PARTICIPATION_FRACTION of the sum, and
    every body whose share is within 10 % of the smallest of them (a mode spread evenly over
    bodies names them all, not an arbitrary subset)."""
    order = sorted(shares, key=lambda b: -shares[b])
    total = sum(shares.values()) or 1.0
    out, acc = [], 0.0
    for b in order:
        out.append(b)
        acc += shares[b]
        if acc >= PARTICIPATION_FRACTION * total - 1e-12:
            break
    floor = 0.9 * shares[out[-1]]
    return out + [b for b in order[len(out):] if shares[b] >= floor and shares[b] > 0.0]


class _Participants:
    """:func:`_participants` of one group's bodies in every mode, sorted and counted at once:
    ``F`` (bodies, modes) their shares in the group's row order, ``names`` the bodies; the
    same sums in the same order as the one-mode version (a stable sort by share, sequential
    sums). ``self[i]``: the bodies of mode i."""

    def __init__(self, names: list[str], F: np.ndarray):
        self.names = names
        self.order, self.keep = _participant_order(F)

    def __getitem__(self, i: int) -> list[str]:
        names = self.names
        return [names[b] for b, kept in zip(self.order[i], self.keep[i]) if kept]


def _participant_order(F: np.ndarray) -> tuple[list, list]:
    """Per mode: the bodies' order by share and whether each (in that order) is named."""
    k, n_modes = F.shape
    order = np.argsort(-F, axis=0, kind="stable")
    S = np.take_along_axis(F, order, axis=0)
    total = F[0].copy()
    for r in range(1, k):
        total += F[r]
    total[total == 0.0] = 1.0
    reached = np.cumsum(S, axis=0) >= PARTICIPATION_FRACTION * total - 1e-12
    n_out = np.where(reached.any(axis=0), np.argmax(reached, axis=0) + 1, k)
    floor = 0.9 * S[n_out - 1, np.arange(n_modes)]
    extra = (np.arange(k)[:, None] >= n_out) & (S >= floor) & (S > 0.0)
    keep = (np.arange(k)[:, None] < n_out) | extra
    return order.T.tolist(), keep.T.tolist()


def _solid_wheelsets(model) -> set[str]:
    """Running-gear bodies on a solid axle (lateral, yaw and a station): the description's
    running gears say which (``wheels = "solid"``), else every body of kind ``"wheelset"``."""
    bodies = [b for b in model.reduction.topology.bodies
              if b.station is not None and {"y", "yaw"} <= set(b.dofs)]
    gears = getattr(model.description, "running_gears", None)
    if gears:
        return {b.name for b in bodies if b.station < len(gears)
                and getattr(gears[b.station], "wheels", "solid") == "solid"}
    return {b.name for b in bodies if b.kind == "wheelset"}


def topology_labels(model, eigenvalues: np.ndarray, shapes: np.ndarray,
                    keys: list[tuple[str, str]], fractions: np.ndarray, oscillatory_hz: float,
                    second_fraction: float, speed: float | None = None) -> list[str]:
    """Labels naming body and motion (module docstring) from :func:`body_energy_fractions`.

    Parameters
    ----------
    model : Model
        Built from a topology (``model.reduction`` set).
    eigenvalues : ndarray of complex (n_modes,)
    shapes : ndarray of complex (ndof, n_modes)
    keys, fractions
        From :func:`body_energy_fractions`.
    oscillatory_hz : float
        A mode is oscillatory above this damped frequency [Hz].
    second_fraction : float
        A second motion enters the label when it holds at least this share [-].
    speed : float, optional
        V [m/s] of the analysis: the hunting test then compares the whole kinematic relation
        ψ = (s/V) y, not its phase only.
    """
    topo = model.reduction.topology
    kind_of = {b.name: b.kind for b in topo.bodies}
    groups: dict[tuple[str, str], list[int]] = {}
    for r, (body, motion) in enumerate(keys):
        groups.setdefault((kind_of[body], motion), []).append(r)
    gkeys = list(groups)
    # every mode at once: the groups' shares, the running gear's lateral + yaw share and each
    # solid wheelset's lateral + yaw share (one matrix product each)
    G = np.zeros((len(gkeys), len(keys)))
    for g, rows in enumerate(groups.values()):
        G[g, rows] = 1.0
    totals_all = G @ fractions
    planar = np.array([kind_of[b] in RUNNING_GEAR_KINDS and m in LATERAL_PLANE
                       for b, m in keys], float)
    gear_all = planar @ fractions if len(keys) else np.zeros(len(eigenvalues))
    solid = sorted(_solid_wheelsets(model))
    where = {b: k for k, b in enumerate(solid)}
    S = np.zeros((len(solid), len(keys)))
    for r, (b, m) in enumerate(keys):
        if b in where and m in ("lateral", "yaw"):
            S[where[b], r] = 1.0
    solid_all = S @ fractions
    moving = fractions.any(axis=0).tolist()
    red = model.reduction
    # every mode's first and second group, oscillation and damping at once; the loop below
    # reads plain Python numbers (numpy scalars cost more than the arithmetic on them)
    n_modes = len(eigenvalues)
    if len(gkeys):
        first_all = np.argmax(totals_all, axis=0)
        rest = totals_all.copy()
        rest[first_all, np.arange(n_modes)] = -1.0
        second_all = np.argmax(rest, axis=0).tolist() if len(gkeys) > 1 else [None] * n_modes
        second_share = (rest.max(axis=0).tolist() if len(gkeys) > 1 else [0.0] * n_modes)
        first_all = first_all.tolist()
    mag = np.abs(eigenvalues)
    oscillatory_all = (np.abs(eigenvalues.imag) / (2 * np.pi) > oscillatory_hz).tolist()
    zeta_all = np.where(mag > 0, -eigenvalues.real / np.where(mag > 0, mag, 1.0), 1.0).tolist()
    gear_list = np.asarray(gear_all).tolist()
    names = {g: [keys[r][0] for r in rows] for g, rows in groups.items()}
    # each group's bodies that carry its motion, every mode at once
    parts = {g: _Participants(names[g], fractions[rows])
             for g, rows in groups.items()}
    # a conjugate pair has the same energy shares to the bit: its words are made once
    words: dict[bytes, str] = {}
    labels = []
    for i, s in enumerate(eigenvalues):
        oscillatory = oscillatory_all[i]
        who = None
        if (solid and oscillatory and zeta_all[i] < HUNTING_MAX_DAMPING
                and gear_list[i] >= HUNTING_ENERGY):
            who = _hunting(red, dict(zip(solid, solid_all[:, i].tolist())), shapes[:, i], s,
                           speed)
        if who is not None:
            label = describe(who, "hunting", kind_of[who[0]])
        elif not moving[i]:                 # no body moves (a mode of internal states only)
            label = "no body motion"
        else:
            seen = fractions[:, i].tobytes()
            label = words.get(seen)
            if label is None:
                first, second = gkeys[first_all[i]], second_all[i]
                label = _words(parts[first][i], first)
                if second is not None and second_share[i] >= second_fraction:
                    g2 = gkeys[second]
                    label = _join(label, _words(parts[g2][i], g2), parts[first][i],
                                  parts[g2][i], first, g2)
                words[seen] = label
        if not oscillatory:
            label += " (aperiodic)"
        labels.append(label)
    return labels


def _words(bodies: list[str], g) -> str:
    """Words for group ``g`` = (kind, motion) carried by ``bodies``."""
    return describe(bodies, g[1], g[0])


def _join(first: str, second: str, bodies1: list[str], bodies2: list[str], g1, g2) -> str:
    """Two motions of one body kind: ``car 4 lateral+roll``, ``car yaw+lateral (cars
    9–13)`` (the bodies of both); of two kinds: ``car 4 lateral+bogie 1 yaw``."""
    if g1[0] == g2[0]:
        bodies = list(bodies1)
        bodies += [b for b in bodies2 if b not in bodies]
        return describe(bodies, f"{g1[1]}+{g2[1]}", g1[0])
    return f"{first}+{second}"


def _hunting(red, per_body: dict[str, float], shape, s, speed) -> list[str] | None:
    """The solid wheelsets that hunt in this mode (largest lateral + yaw energy first), or
    None; ``per_body``: each solid wheelset's lateral + yaw share of the energy.

    A hunting mode lives in the running gear's lateral plane (its lateral, roll and yaw hold at
    least ``HUNTING_ENERGY`` of the kinetic energy: checked by the caller) and its wheelsets roll
    kinematically: with no lateral creepage, ẏ = V ψ (Klingel, thesis Annex A), so in a mode
    x e^(st) the yaw is ψ = (s / V) y — its phase leads the lateral displacement's by arg(s).
    The wheelset with the most lateral + yaw energy must meet that: |s y − V ψ| ≤
    ``KINEMATIC_CREEPAGE`` · max(|s y|, |V ψ|) when the speed is known, the phase within
    ``KINEMATIC_PHASE`` otherwise."""
    if not per_body or max(per_body.values()) <= 0.0:
        return None
    bodies = _participants(per_body)
    y = red.row(bodies[0], "y") @ shape
    psi = red.row(bodies[0], "yaw") @ shape
    if abs(y) == 0.0 or abs(psi) == 0.0:
        return None
    if speed is not None:
        slip = abs(s * y - speed * psi) / max(abs(s * y), abs(speed * psi))
        return bodies if slip <= KINEMATIC_CREEPAGE else None
    lag = np.angle(psi / (s * y))           # 0 for the kinematic motion
    return bodies if abs(lag) <= KINEMATIC_PHASE else None


def generic_label(label: str) -> str:
    """A label without body numbers and body lists: ``"car 4 lateral+bogie 3 yaw"`` →
    ``"car lateral+bogie yaw"``, ``"car lateral (cars 3–9)"`` → ``"car lateral"`` (the form a
    search by motion, e.g. an optimisation's ``mode = "car lateral"``, matches)."""
    text = re.sub(r" \((?!aperiodic\))[^)]*\)", "", label)
    return re.sub(r" \d+(?=[ +]|$)", "", text)


def label_matches(text: str, label: str) -> bool:
    """Whether ``text`` (any case) is part of ``label`` or of its :func:`generic_label`."""
    t = text.lower()
    return t in label.lower() or t in generic_label(label).lower()
