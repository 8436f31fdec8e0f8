"""The Talgo set built from its topology equals the thesis's assembly it replaced.

Reference: ``data/talgo_assembly_reference.npz``, the matrices, static loads and track-input
maps written by the hand-indexed assembly (``model/assembly.py``) at the commit stored in the
file, for three sets: the 13-car and 5-car examples, and the 5-car set with every option
(rodal roll kept, carbody gravity roll, both ends restrained, rigid-front inter-car dampers,
solid axles). The closed forms of the thesis are checked by ``test_linear_closed_forms.py``.
"""

import copy
from pathlib import Path

import numpy as np
import pytest

import raildyn
from raildyn.linear.statespace import input_matrices
from raildyn.model.topology import eliminate
from raildyn.model.builders.talgo import talgo_topology
from raildyn.spec.schema import read_toml
from raildyn.spec.train import parse

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
REFERENCE = np.load(Path(__file__).parent / "data" / "talgo_assembly_reference.npz")


def _all_options():
    raw = copy.deepcopy(read_toml(EXAMPLES / "talgo_like_5.toml"))
    ic = raw["intercar_types"]["standard"]
    del ic["yaw_stiffness"], ic["yaw_damping"]
    ic["longitudinal_dampers"] = {"series_stiffness": 5e6, "lateral_offset": 1.3,
                                  "velocities": [0.0, 0.01, 0.05], "forces": [0.0, 15e3, 40e3]}
    raw["model"] = {"rodal_roll_in_suspension": True, "carbody_gravity_roll": True}
    raw["rear_end"] = {"condition": "restrained", "lateral_stiffness": 2e6,
                       "lateral_damping": 2e5, "yaw_stiffness": 5e7, "yaw_damping": 1e6}
    raw["front_end"] = dict(raw["rear_end"])
    raw["running_gears"]["rodal"]["wheels"] = "solid"
    raw["contact"]["f11"] = 6.5e6
    return parse(raw)


SETS = {"talgo13": lambda: raildyn.load(EXAMPLES / "talgo_like_13.toml"),
        "talgo5": lambda: raildyn.load(EXAMPLES / "talgo_like_5.toml"),
        "talgo5_all_options": _all_options}


def _rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300) if b.size else 0.0


@pytest.mark.parametrize("key", SETS)
def test_matrices_equal_the_thesis_assembly(key):
    model = raildyn.assemble(SETS[key]())
    for name in ("M", "K", "D0", "D1", "G", "Sf", "Sq", "Ss", "axle_loads"):
        ref = REFERENCE[f"{key}.{name}"]
        got = np.asarray(getattr(model, name))
        assert got.shape == ref.shape, name
        assert _rel(got, ref) < 1e-10, name
    for name, got in input_matrices(model, 50.0).items():
        assert _rel(got, REFERENCE[f"{key}.inputs50.{name}"]) < 1e-10, name


@pytest.mark.parametrize("key", SETS)
def test_free_set_eigenvalues_unchanged(key):
    """Eigenvalues at 50 m/s from the reference matrices and from the topology model, 1e-8
    relative (each eigenvalue against its nearest)."""
    model = raildyn.assemble(SETS[key]())
    got = np.sort_complex(raildyn.modes(model, 50.0).eigenvalues)
    M, K = REFERENCE[f"{key}.M"], REFERENCE[f"{key}.K"]
    D = REFERENCE[f"{key}.D0"] + REFERENCE[f"{key}.D1"] / 50.0 + 50.0 * REFERENCE[f"{key}.G"]
    Sf, Sq, Ss = (REFERENCE[f"{key}.{a}"] for a in ("Sf", "Sq", "Ss"))
    n, ni = M.shape[0], Ss.shape[0]
    Minv = np.linalg.inv(M)
    A = np.zeros((2 * n + ni, 2 * n + ni))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -Minv @ K
    A[n:2 * n, n:2 * n] = -Minv @ D
    A[n:2 * n, 2 * n:] = Minv @ Sf
    A[2 * n:, :n] = Sq
    A[2 * n:, 2 * n:] = Ss
    ref = np.linalg.eigvals(A)
    scale = np.abs(ref).max()
    for lam in got:
        assert np.abs(ref - lam).min() <= 1e-8 * max(abs(lam), 1e-3 * scale)


def test_static_loads_are_the_rail_reactions_and_sum_to_the_weight():
    train = SETS["talgo13"]()
    model = raildyn.assemble(train)
    g = train.options.gravity
    weight = g * (sum(c.mass for c in train.cars) + sum(r.mass for r in train.running_gears))
    assert model.axle_loads.sum() == pytest.approx(weight, rel=1e-12)


def test_natural_coordinates_give_the_thesis_kinematics():
    """Carbody yaw (y_{k+1} − y_k)/a, pitch (z_k − z_{k+1})/a, rodal yaw on the guidance
    bisector (eq. 5.1–5.4) come out of the constraint elimination."""
    train = SETS["talgo5"]()
    red = eliminate(talgo_topology(train), train.contact.e0)
    n = train.n_rodales
    a = train.cars[0].length
    names = list(red.names)
    T = red.T.toarray()
    yaw2 = T[red.index[("car 2", "yaw")]]
    assert yaw2[names.index("y3")] == pytest.approx(1 / a)
    assert yaw2[names.index("y2")] == pytest.approx(-1 / a)
    pitch2 = T[red.index[("car 2", "pitch")]]
    assert pitch2[names.index("z2")] == pytest.approx(1 / a)
    assert pitch2[names.index("z3")] == pytest.approx(-1 / a)
    psi3 = T[red.index[("rodal 3", "yaw")]]    # bisector of cars 2 and 3
    assert psi3[names.index("y2")] == pytest.approx(-0.5 / a)
    assert psi3[names.index("y4")] == pytest.approx(0.5 / a)
    assert psi3[names.index("y3")] == pytest.approx(0.0, abs=1e-15)
    psi1 = T[red.index[("rodal 1", "yaw")]]    # 3/2 β1 − 1/2 β2
    assert psi1[names.index("y1")] == pytest.approx(-1.5 / a)
    assert psi1[names.index("y2")] == pytest.approx(2.0 / a)
    assert psi1[names.index("y3")] == pytest.approx(-0.5 / a)
    assert n == 6
