"""`gaitopt reproduce --all` writes index.html: a gallery card for every
figure case with its claim, its measured numbers and its animation (the
case's own page, embedded), each of which opens with no console errors."""

from __future__ import annotations

import json

from conftest import ROOT, SHOTS, WORK, run

# a reduced run (40 intervals per stance instead of 240) keeps it to seconds
INTERVALS = "40"


def test_reproduce_all_writes_a_gallery_that_opens_every_case(watched):
    out = WORK / "gallery"
    r = run(["reproduce", "--all", "--intervals", INTERVALS, "--out", out, "--quiet"])
    assert r.returncode in (0, 1), r.stderr  # 1: some case found no gait (listed as failed)
    assert "error" not in r.stderr, r.stderr
    index = out / "index.html"
    assert f"wrote {index}" in r.stdout
    presets = sorted(p.stem for p in (ROOT / "config" / "cases").glob("*.toml"))

    w = watched(viewport=(1200, 900))
    page = w.open(index.as_uri())
    cards = page.eval_on_selector_all(".card", "els => els.map(e => e.dataset.case)")
    assert cards == presets
    gallery = page.evaluate("gaitGallery.cases")
    solved = [c for c in gallery if c["page"]]
    assert len(solved) >= len(presets) - 2, [c["status"] for c in gallery if not c["page"]]
    for c in gallery:
        card = page.locator(f"#case-{c['name']}")
        text = card.inner_text()
        claim = json.loads((out / f"{c['name']}.json").read_text())["spec"]["meta"]["claim"]
        assert claim in text
        if c["page"]:
            data = json.loads((out / f"{c['name']}.json").read_text())
            assert f"{data['metabolic_cost']:.4f}" in text or "e-" in text
            assert data["structure"] in text
            # its embedded animation loads (lazy iframes load once scrolled to)
            card.scroll_into_view_if_needed()
            frame = page.frame_locator(f"#case-{c['name']} iframe")
            frame.locator("#anim").wait_for()
    page.evaluate("window.scrollTo(0, 0)")
    page.screenshot(path=str(SHOTS / "gallery.png"))
    assert w.errors == [], w.errors
    assert w.failed == [], w.failed
    assert all(u.startswith("file://") for u in w.requests), w.requests

    # every case page opens on its own, cleanly
    v = watched()
    for c in solved:
        v.errors.clear()
        v.failed.clear()
        p = v.open((out / c["page"]).as_uri())
        p.wait_for_function("window.gaitViewer !== undefined")
        assert p.evaluate("gaitViewer.data.spec.meta.name") == c["name"]
        assert v.errors == [], (c["name"], v.errors)
        assert v.failed == [], (c["name"], v.failed)
        assert (out / c["page"]).stat().st_size < 1_500_000
