"""Fuzzing the consist format (docs/vehicles.md): the Cooperrider car and a 3-car Jakobs set
with hostile or out-of-range values end in a clear error (RaildynError) or a valid model —
never another exception. 150 derandomised inputs per description."""

from __future__ import annotations

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from raildyn.errors import RaildynError  # noqa: E402
from raildyn.spec.schema import read_toml  # noqa: E402
from raildyn.spec.vehicles import CONSIST_SCHEMA  # noqa: E402

from ..conftest import EXAMPLES  # noqa: E402
from .test_fuzz_inputs import FUZZ, _apply, _mutations  # noqa: E402

COOPER = read_toml(EXAMPLES / "cooperrider_car.toml")
JAKOBS = read_toml(EXAMPLES / "tgv_like.toml")
JAKOBS["consist"] = ["trailers"]
JAKOBS.pop("couplings")
JAKOBS["vehicle_types"]["trailers"]["carbodies"] = ["trailer*3"]
JAKOBS["vehicle_types"]["trailers"]["bogies"] = ["jakobs*4"]
FEW = settings(FUZZ, max_examples=150)


def _check(raw):
    from raildyn.linear.modal import modes
    from raildyn.model.assembly import assemble
    from raildyn.spec.vehicles import parse
    try:
        model = assemble(parse(raw))
        assert all(np.isfinite(getattr(model, k)).all() for k in ("M", "K", "D0", "D1", "G"))
        if model.n_states <= 80:
            assert np.isfinite(modes(model, 30.0).eigenvalues).all()
    except RaildynError:
        pass


@FEW
@given(st.data())
def test_cooperrider_descriptions(data):
    _check(_apply(COOPER, data.draw(_mutations(COOPER, CONSIST_SCHEMA))))


@FEW
@given(st.data())
def test_jakobs_descriptions(data):
    _check(_apply(JAKOBS, data.draw(_mutations(JAKOBS, CONSIST_SCHEMA))))
