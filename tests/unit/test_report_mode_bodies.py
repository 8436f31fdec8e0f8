"""The HTML report's mode animation for a topology model (no browser needed): the page
carries, for each least-damped mode, every body's box and complex motion as the modal
result's Dataset holds them, with the drawing's scale."""

import html
import json
import re

import numpy as np
import pytest

import raildyn
from raildyn.report.html import build_report
from raildyn.results.bodies import BodyShapes

from ..conftest import EXAMPLES
from .bogie_car import bogie_car_model
from .test_mode_labels_topology import SPREAD_KX


def test_report_animates_every_body_of_a_bogie_car(tmp_path):
    res = raildyn.modes(bogie_car_model(primary_kx=SPREAD_KX), 40.0)
    res.to_netcdf(tmp_path / "modes.nc")
    page = build_report([tmp_path])
    blob = re.search(r"data-modes='([^']*)'", page).group(1)
    modes = json.loads(html.unescape(blob))
    assert 1 <= len(modes) <= 6
    b = res.bodies
    # the least-damped oscillatory modes, least damped first
    osc = [i for i in range(len(res.eigenvalues))
           if res.eigenvalues[i].imag > 0 and res.frequencies[i] > 1e-3]
    chosen = sorted(osc, key=lambda i: res.damping_ratios[i])[:len(modes)]
    for rec, i in zip(modes, chosen):
        assert rec["label"] == res.labels[i]
        assert [o["name"] for o in rec["bodies"]] == list(b.names)
        assert rec["scale"] == pytest.approx(b.scale(i), rel=1e-12)
        for k, o in enumerate(rec["bodies"]):
            assert (o["x"], o["L"], o["W"]) == pytest.approx(
                (b.x[k], b.length[k], b.width[k]), abs=1e-6)
            q = np.array(o["q"])                        # y, z, pitch, yaw: (re, im)
            np.testing.assert_allclose(q[:, 0] + 1j * q[:, 1], b.shapes[k, [0, 1, 3, 4], i],
                                       atol=1e-6)
    assert "polygon" in page and "moveBodies" in page


def test_body_shapes_read_back_from_a_dataset_without_bodies_is_none():
    res = raildyn.modes(raildyn.load(EXAMPLES / "wheelset_rig.toml"), 40.0)
    assert BodyShapes.from_dataset(res.to_dataset()) is None
