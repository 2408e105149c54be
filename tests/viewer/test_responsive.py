"""Every kind of page works on a phone and on a wide screen: at 420 × 900
and 1400 × 900 the page does not scroll sideways and no visible text is
drawn below 10 px (SVG text measured on screen, through its transforms).
Pages: a gait viewer page of each viewer case, a reproduce gallery and a
sweep map."""

from __future__ import annotations

import shutil

import pytest

from conftest import ROOT, WORK, run

MIN_TEXT_PX = 10.0

MEASURE = """() => {
  const doc = document.documentElement;
  const small = [];
  for (const e of document.querySelectorAll('body *')) {
    const own = Array.from(e.childNodes).some(n => n.nodeType === 3 && n.textContent.trim());
    if (!own) continue;
    const r = e.getBoundingClientRect();
    if (r.width === 0 || r.height === 0) continue;
    const cs = getComputedStyle(e);
    if (cs.visibility === 'hidden' || cs.display === 'none') continue;
    let px = parseFloat(cs.fontSize);
    if (e instanceof SVGElement) {
      const m = e.getScreenCTM();
      if (m) px *= Math.sqrt(Math.abs(m.a * m.d - m.b * m.c));
    }
    if (px < %s) small.push(e.tagName + ' ' + px.toFixed(1) + ' px: ' + e.textContent.trim().slice(0, 40));
  }
  return { overflow: doc.scrollWidth - doc.clientWidth, small: small };
}""" % MIN_TEXT_PX


@pytest.fixture(scope="module")
def pages(cases) -> dict[str, str]:
    out = {f"viewer {k}": c.url for k, c in cases.items()}
    gallery = WORK / "responsive-gallery"
    r = run(["reproduce", "4a", "10a", "--intervals", "40", "--out", gallery, "--quiet"])
    assert r.returncode == 0, r.stderr
    out["gallery"] = (gallery / "index.html").as_uri()
    sweep = WORK / "responsive-sweep"
    shutil.rmtree(sweep, ignore_errors=True)
    shutil.copytree(ROOT / "tests" / "data" / "sweeps" / "springy_k16_smoothed", sweep)
    r = run(["view", sweep])
    assert r.returncode == 0, r.stderr
    out["sweep map"] = (sweep / "map.html").as_uri()
    return out


@pytest.mark.parametrize("width", [420, 1400])
def test_every_page_fits_the_screen_with_legible_text(pages, watched, width):
    for name, url in pages.items():
        w = watched(viewport=(width, 900))
        page = w.open(url)
        # the legibility pass runs on the next animation frame after load
        page.wait_for_function("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))")
        got = page.evaluate(MEASURE)
        assert got["overflow"] <= 0, f"{name} at {width} px scrolls sideways by {got['overflow']} px"
        assert got["small"] == [], f"{name} at {width} px: {got['small'][:5]}"
        assert w.errors == [], (name, w.errors)
