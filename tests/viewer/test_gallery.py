"""`gaitopt reproduce --all` writes index.html: a gallery card for every
figure case with its claim, its measured numbers and its animation (the
case's own page, embedded), each of which opens with no console errors."""

from __future__ import annotations

import json
import time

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

    # summary.md's verdict per case (its 4th column)
    verdicts = {}
    for line in (out / "summary.md").read_text().splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 4 and cells[1] in presets:
            verdicts[cells[1]] = cells[4]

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
            # the gait class beside the structure, from its own JSON: a
            # two-legged hop next to a claim of running must say it is one
            assert f"{data['structure']} ({data['gait_class']})" in text, text
            # the card's verdict is summary.md's, coloured by whether it holds
            line = card.locator(".verdict").inner_text()
            assert line.startswith(("claim holds", "claim differs: ")), line
            assert line.replace("|", "/") == verdicts[c["name"]], (line, verdicts[c["name"]])
            kind = "holds" if line == "claim holds" else "differs"
            assert card.locator(f".verdict.{kind}").count() == 1
            # the force thumbnail: both legs over one stride, its top the
            # gait's peak force (the highest sample, thinned, within 2 %)
            thumb = card.locator("svg.thumb")
            assert thumb.count() == 1 and thumb.locator("polyline").count() == 2
            forces = [f for k in ("leg_force_1", "leg_force_2") for f in data["samples"][k]]
            lf = c["measured"]["leg_forces"]
            assert lf["t"][0] == 0.0 and lf["t"][-1] == 1.0 and len(lf["t"]) <= 110
            top = max(lf["leg_force_1"] + lf["leg_force_2"])
            assert abs(top - max(forces)) <= 0.02 * max(forces), (top, max(forces))
            assert f"{data['peak_leg_force']:.2f} m g" in thumb.get_attribute("aria-label")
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


def frame_playing(page, name: str) -> bool | None:
    """Whether card `name`'s embedded viewer plays (None: not loaded)."""
    el = page.query_selector(f"#case-{name} iframe")
    frame = el.content_frame() if el else None
    if frame is None or not frame.url.startswith("file:"):
        return None
    frame.wait_for_function("window.gaitViewer !== undefined")
    return frame.evaluate("gaitViewer.isPlaying()")


def expect_playing(page, name: str, want: bool, timeout_s: float = 15.0) -> None:
    """Wait (polling, not a fixed sleep) until card `name`'s viewer plays
    or is paused as `want`; fail with what it does after `timeout_s`."""
    deadline = time.monotonic() + timeout_s
    got = None
    while time.monotonic() < deadline:
        got = frame_playing(page, name)
        if got is want:
            return
        page.wait_for_timeout(50)
    raise AssertionError(f"{name}: playing = {got}, wanted {want}")


def test_only_cards_in_view_animate_and_all_can_be_paused(watched, browser):
    out = WORK / "gallery-motion"
    cases = ["fig04a_walk", "fig04d_run", "fig05_pendular_run", "fig11_kneed_walk", "fig14_springy_work_free", "fig15_springy_walk"]
    r = run(["reproduce", *cases, "--intervals", INTERVALS, "--out", out, "--quiet"])
    assert r.returncode == 0, r.stderr
    index = (out / "index.html").as_uri()
    w = watched(viewport=(1200, 500))
    page = w.open(index)
    # the first card plays; the last, several screens down, is not even loaded
    expect_playing(page, cases[0], True)
    assert frame_playing(page, cases[-1]) is None
    assert page.evaluate("gaitGallery.loaded()") < len(cases)
    # scrolled to the last card: it loads and plays, the first pauses
    page.locator(f"#case-{cases[-1]}").scroll_into_view_if_needed()
    expect_playing(page, cases[-1], True)
    expect_playing(page, cases[0], False)
    # pause all (the control stays on screen), then play again what is in view
    page.click("#pause-all")
    assert page.evaluate("gaitGallery.paused()") is True
    assert page.locator("#pause-all").get_attribute("aria-pressed") == "true"
    expect_playing(page, cases[-1], False)
    page.click("#pause-all")
    expect_playing(page, cases[-1], True)
    assert w.errors == [], w.errors
    # a reader who asked for reduced motion sees still frames, and says so
    still = browser.new_page(viewport={"width": 1200, "height": 500}, reduced_motion="reduce")
    try:
        still.goto(index, wait_until="load")
        still.wait_for_function("window.gaitGallery !== undefined")
        expect_playing(still, cases[0], False)
        assert still.locator("#pause-all").is_disabled()
        assert "reduced motion" in still.locator("#pause-all").inner_text()
    finally:
        still.close()
