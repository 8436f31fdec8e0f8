"""The HTML report's train section reads a consist file (bogie cars, no articulated set)."""

from pathlib import Path

import raildyn
from raildyn.report.html import build_report

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_report_lists_a_consist_files_fields(tmp_path):
    """A stability result of the Cooperrider car and its file: the section names the consist
    and lists its fields with their values (DYTSI's G of [nonlinear], the carbody mass)."""
    train = EXAMPLES / "cooperrider_car.toml"
    raildyn.stability(raildyn.load(train), "100:110:5").to_netcdf(tmp_path / "stability.nc")
    html = build_report([tmp_path], train, "Cooperrider")
    assert "Cooperrider car (DYTSI parameters)" in html
    section = html[html.index("Train description"):]
    assert "nonlinear.shear_modulus" in section
    assert "1.4384e+11" in section or "143840000000" in section
    assert "carbody_types.cooperrider.mass" in section and "44388" in section
