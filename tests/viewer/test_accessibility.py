"""Every kind of page passes axe-core (the accessibility engine of
Deque, bundled by axe-playwright-python) with no violations, at a phone's
width and a wide screen's: names for every control and image, contrast,
landmarks, ARIA used as specified. The script is injected into the page
by Playwright, so the page itself still makes no request; embedded frames
(the gallery's animations) are checked as pages of their own."""

from __future__ import annotations

import pytest
from axe_playwright_python.sync_playwright import Axe

from conftest import settle

AXE = Axe()


def describe(violations: list[dict]) -> list[str]:
    out = []
    for v in violations:
        where = "; ".join(" ".join(n["target"]) for n in v["nodes"][:3])
        out.append(f"{v['id']} ({v['impact']}, {len(v['nodes'])} nodes): {v['help']} at {where}")
    return out


@pytest.mark.parametrize("width", [420, 1400])
def test_every_page_has_no_axe_violations(pages, watched, width):
    for name, url in pages.items():
        w = watched(viewport=(width, 900))
        page = w.open(url)
        settle(page)
        # frames are left out: an embedded gait page is tested as a page of
        # its own, and axe's messages to a file:// frame only raise warnings
        got = AXE.run(page, options={"resultTypes": ["violations"], "iframes": False}).response
        # the engine ran its rules (colour contrast, names, landmarks, ARIA)
        ran = {r["id"] for r in got["passes"] + got["incomplete"] + got["violations"]}
        assert got["testEngine"]["name"] == "axe-core" and {"color-contrast", "document-title"} <= ran, ran
        assert got["violations"] == [], f"{name} at {width} px: {describe(got['violations'])}"
        assert w.errors == [], (name, w.errors)
