"""Every kind of page works on a phone and on a wide screen: at 420 × 900
and 1400 × 900 the page does not scroll sideways and no visible text is
drawn below 10 px (SVG text measured on screen, through its transforms).
Pages (the `pages` fixture): a gait viewer page of each viewer case, a
reproduce gallery and a sweep map. On the map no two texts overprint."""

from __future__ import annotations

import pytest

from conftest import settle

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


@pytest.mark.parametrize("width", [420, 1400])
def test_every_page_fits_the_screen_with_legible_text(pages, watched, width):
    for name, url in pages.items():
        w = watched(viewport=(width, 900))
        page = w.open(url)
        # the legibility pass runs on the next animation frame after load
        settle(page)
        got = page.evaluate(MEASURE)
        assert got["overflow"] <= 0, f"{name} at {width} px scrolls sideways by {got['overflow']} px"
        assert got["small"] == [], f"{name} at {width} px: {got['small'][:5]}"
        assert w.errors == [], (name, w.errors)


OVERLAPS = """() => {
  const t = Array.from(document.querySelectorAll('#map text')).filter(e => {
    const cs = getComputedStyle(e);
    return cs.display !== 'none' && getComputedStyle(e.parentNode).display !== 'none';
  }).map(e => [e.textContent, e.getBoundingClientRect()]).filter(([_, r]) => r.width > 0);
  const hits = [];
  for (let i = 0; i < t.length; i++) for (let j = i + 1; j < t.length; j++) {
    const [a, r] = t[i], [b, q] = t[j];
    // 1 px of slack: glyph boxes include their side bearings
    if (r.left < q.right - 1 && q.left < r.right - 1 && r.top < q.bottom - 1 && q.top < r.bottom - 1) hits.push(a + ' / ' + b);
  }
  return { texts: t.length, hits: hits };
}"""


@pytest.mark.parametrize("width", [420, 1400])
def test_no_text_of_the_map_overprints_another(pages, watched, width):
    # tick labels, axis titles, contour labels and cell letters: at a
    # phone's width the text is drawn larger and the map must make room
    page = watched(viewport=(width, 900)).open(pages["sweep map"])
    settle(page)
    got = page.evaluate(OVERLAPS)
    assert got["texts"] > 20, got
    assert got["hits"] == [], f"at {width} px: {got['hits'][:8]}"
