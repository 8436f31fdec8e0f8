"""``raildyn report`` opened in a real headless browser (Debian's Chromium driven by Playwright):
the page loads with no console error, every inlined plot decodes (naturalWidth > 0), the
mode-shape animations exist and move, and a screenshot is taken. Skips when Chromium or
Playwright is not installed (``apt-get install chromium``; ``pip install playwright``; never
``playwright install``)."""

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from raildyn.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if os.path.exists("/usr/bin/chromium")
                                        else None)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    assert main(["modes", str(EXAMPLES / "talgo_like_5.toml"), "--speed", "40",
                 "--out", str(d / "modes")]) == 0
    shutil.copy(EXAMPLES / "talgo_like_5.toml", d / "modes")
    assert main(["stability", str(EXAMPLES / "talgo_like_5.toml"), "--speeds", "10:150:10",
                 "--out", str(d / "stab")]) == 0
    study = d / "s.toml"
    study.write_text(f"""[study]
train = "{EXAMPLES / 'talgo_like_5.toml'}"
analysis = "least_damping"
[analysis]
speeds = [30.0, 90.0]
[[parameters]]
path = "intercar_types.standard.yaw_stiffness"
values = [1.0e5, 1.0e6, 1.0e7]
[[parameters]]
path = "intercar_types.standard.yaw_damping"
values = [1.0e4, 1.0e5, 1.0e6]
""")
    assert main(["study", str(study), "--workers", "1", "--out", str(d / "study")]) == 0
    out = d / "report.html"
    assert main(["report", str(d / "modes"), str(d / "stab"), str(d / "study"), "-o",
                 str(out)]) == 0
    return out


def test_report_is_self_contained(report):
    """Nothing is fetched from elsewhere: no src/href/url() pointing off the file (inlined
    plotly.js mentions URLs in its code and licence text, which are never loaded; the browser
    test below also checks that the page makes no request at all)."""
    import re
    full = report.read_text()
    assert not re.findall(r"<script[^>]*\bsrc\s*=", full, re.I)     # every script inlined
    text = re.sub(r"<script[^>]*>.*?</script>", "", full, flags=re.S | re.I)   # markup only
    assert not re.findall(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", text, re.I)
    assert not re.findall(r"""url\(\s*["']?\s*(?:https?:)?//""", text, re.I)
    assert "<link" not in text
    assert full.count("data:image/png;base64,") >= 4   # root locus, damping, study maps
    for section in ("Train description", "Modes", "Stability versus speed", "Parametric study"):
        assert section in full


def test_report_renders_in_chromium(report, tmp_path):
    if CHROMIUM is None:
        pytest.skip("Chromium not installed (apt-get install -y chromium)")
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="Playwright not installed (pip install playwright)")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1300, "height": 1800})
        errors = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        requests = []
        page.on("request", lambda r: requests.append(r.url)
                if not r.url.startswith(("file:", "data:", "blob:")) else None)
        page.goto(report.as_uri())
        page.wait_for_load_state("load")
        widths = page.evaluate("Array.from(document.images).map(i => i.naturalWidth)")
        n_anim = page.evaluate("window.raildynAnimations")
        plotly_traces = page.evaluate(
            "Array.from(document.querySelectorAll('.interactive .plotly-graph-div'))"
            ".map(g => g.querySelectorAll('.scatterlayer .trace').length)")
        # the Talgo set is a topology model: each mode animates every body in both views
        n_polygons = page.evaluate("document.querySelectorAll('.mode polygon.body').length")
        names = page.evaluate("Array.from(document.querySelector('.mode').querySelectorAll("
                              "'polygon.body')).map(p => p.getAttribute('data-body'))")
        frames0 = page.evaluate("window.raildynFrames")
        first = page.evaluate("document.querySelector('.mode polygon.body')"
                              ".getAttribute('points')")
        page.wait_for_timeout(400)
        later = page.evaluate("document.querySelector('.mode polygon.body')"
                              ".getAttribute('points')")
        frames1 = page.evaluate("window.raildynFrames")
        # the page moves a box as raildyn.results.bodies.outline does
        probe = {"x": 20.0, "h": 1.1, "L": 13.0, "W": 2.9, "D": 1.4}
        q = [0.01, 0.02, 0.003, 0.004]                   # y, z, pitch, yaw (scaled)
        js_corners = {v: page.evaluate(f"window.raildynCorners({probe}, {q}, '{v}')")
                      for v in ("plan", "side")}
        shot = tmp_path / "report.png"
        page.screenshot(path=str(shot), full_page=True)
        browser.close()
    assert errors == []
    assert requests == []                  # opens offline: nothing fetched
    assert len(widths) >= 4 and all(w > 0 for w in widths)
    assert n_anim >= 1
    assert first and later and first != later          # the mode shape moves
    assert frames1 > frames0                            # frame after frame
    from raildyn.results.bodies import outline
    dof = [q[0], q[1], 0.0, q[2], q[3]]
    for v, size in (("plan", probe["W"]), ("side", probe["D"])):
        X, Y = outline(v, probe["x"], probe["h"], probe["L"], size, dof, 1.0)
        np.testing.assert_allclose(js_corners[v], np.column_stack([X, Y]), atol=1e-12)
    bodies = [f"car {k}" for k in range(1, 6)] + [f"rodal {j}" for j in range(1, 7)]
    half = len(names) // 2                               # plan view, then side view
    assert sorted(names[:half]) == sorted(names[half:]) == sorted(bodies)
    assert n_polygons == n_anim * 2 * len(bodies)
    assert shot.stat().st_size > 10_000
    from raildyn.plotting.interactive import available
    if available():                      # the optional interactive root locus drew its traces
        assert plotly_traces and all(n > 0 for n in plotly_traces)
    else:                                # the static fallback alone
        assert plotly_traces == []
