"""The sweep map (`gaitopt view DIR/`) in a real headless browser (Debian's
chromium): a small springless C_w (V, D) sweep and a free-stride COT curve
are solved in the fixture (30 intervals, one start), turned into pages, and
opened from file://. The rendered cells must carry points.csv's winners,
walking must win at the lowest speed and running at the highest (the
springless biped, Srinivasan & Ruina 2006; Srinivasan 2011 §4), hovering a
cell must show that row's numbers and clicking it must load the gait of
that cell's speed and stride; broken directories get a message in the page."""

from __future__ import annotations

import csv
import math
import shutil
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT, SHOTS, run, settle

SPEEDS = [0.2, 0.6, 1.0, 1.4, 1.8]
STRIDES = [0.8, 1.4, 2.0]
RUNNING = {"run", "pendular_run", "grounded_run"}  # the run family (flight or bounce)


def fmt4(v: float) -> str:
    """The page's number format for a cost: four significant digits."""
    a = abs(v)
    if a == 0:
        return "0"
    if a < 1e-4 or a >= 1e4:
        return f"{v:.3e}".replace("e-0", "e-").replace("e+0", "e+")
    return f"{v:.{max(0, 3 - math.floor(math.log10(a)))}f}"


class Sweep:
    """A sweep directory, its table and its map page."""

    def __init__(self, root: Path, name: str, args: list[str]):
        self.dir = root / name
        r = run(["sweep", "--out", self.dir, "--quiet", *args])
        assert r.returncode == 0, f"sweep {name}: {r.stderr}"
        self.view()

    def view(self):
        self.map = self.dir / "map.html"
        r = run(["view", self.dir])
        assert r.returncode == 0, r.stderr
        self.stderr = r.stderr
        with open(self.dir / "points.csv", newline="") as f:
            self.rows = list(csv.DictReader(f))
        self.winners = {r["point_id"]: r for r in self.rows if r["winner"] == "true"}
        self.ids = sorted({r["point_id"] for r in self.rows})

    @property
    def url(self) -> str:
        return self.map.as_uri()


@pytest.fixture(scope="module")
def root():
    d = Path(tempfile.mkdtemp(prefix="gaitopt-sweep-map-"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="module")
def vmap(root) -> Sweep:
    # the three structures of `auto`, springless telescoping biped, work cost
    return Sweep(root, "vmap", ["--intervals", "30", "--starts", "1",
                                "--grid", "speed=0.2:1.8:5", "--grid", "stride_length=0.8:2.0:3"])


@pytest.fixture(scope="module")
def curve(root) -> Sweep:
    return Sweep(root, "cot", ["--intervals", "30", "--starts", "1", "--stride", "free",
                               "--stride-min", "0.4", "--stride-max", "3.0",
                               "--structure", "auto", "--grid", "speed=0.3:1.8:4"])


@pytest.fixture(scope="module")
def slices(root) -> Sweep:
    # a third axis: the phase diagram is drawn per value of the smoothing ε
    return Sweep(root, "eps", ["--intervals", "30", "--starts", "1",
                               "--grid", "speed=[0.2,1.0,1.8]", "--grid", "stride_length=[0.8,1.6]",
                               "--grid", "smoothing=[0.01,0.001]"])


def atlas(root: Path, name: str, where: Path = ROOT / "docs" / "atlas") -> Sweep:
    """A sweep of docs/atlas, or of `where` (solved by gaitopt, committed
    without gaits/)."""
    s = Sweep.__new__(Sweep)
    s.dir = root / name
    shutil.copytree(where / name, s.dir)
    s.view()
    return s


def least_exact_other(sweep: Sweep) -> dict[str, str]:
    """From points.csv alone: the points whose converged row of least exact
    metabolic cost has another gait class than the winner (least smoothed
    objective), with that class."""
    by_point: dict[str, list[dict]] = {}
    for r in sweep.rows:
        by_point.setdefault(r["point_id"], []).append(r)
    out = {}
    for pid, rows in by_point.items():
        ok = [r for r in rows if r["status"] in ("converged", "acceptable") and r["metabolic_cost"]]
        win = [r for r in rows if r["winner"] == "true"]
        if ok and win:
            least = min(ok, key=lambda r: float(r["metabolic_cost"]))
            if (least["gait_class"] or "other") != (win[0]["gait_class"] or "other"):
                out[pid] = least["gait_class"] or "other"
    return out


def open_map(watched, sweep: Sweep):
    w = watched(viewport=(1280, 1000))
    page = w.open(sweep.url)
    page.wait_for_function("window.sweepMap !== undefined")
    return w, page


def cells(page):
    return page.eval_on_selector_all(
        "#map rect.cell", "els => els.map(e => [e.dataset.id, e.dataset.class, +e.dataset.x, +(e.dataset.y || 'NaN')])")


def test_map_loads_cleanly_and_its_cells_are_the_tables_winners(vmap, watched):
    w, page = open_map(watched, vmap)
    assert w.errors == [], w.errors
    assert w.failed == [], w.failed
    assert w.requests == [vmap.url], w.requests  # nothing fetched until a click
    got = cells(page)
    assert len(got) == len(SPEEDS) * len(STRIDES)
    for pid, cls, v, d in got:
        win = vmap.winners.get(pid)
        if win is None:
            assert cls == "failed", pid  # never shown as a class
        else:
            assert cls == win["gait_class"], (pid, cls, win)
            assert (float(win["speed"]), float(win["stride_length"])) == (v, d)
    # the legend names every class that wins somewhere, with what it means
    legend = page.locator("#legend").inner_text()
    for cls in {c for _, c, _, _ in got if c != "failed"}:
        assert cls in legend
    assert "walk–run boundary" in legend and "iso-COT" in legend
    assert "vaults over the stance leg" in legend  # walk explained
    # axes are named with their symbols and units
    texts = page.eval_on_selector_all("#map .axis-title", "els => els.map(e => e.textContent)")
    assert texts == ["speed V [√(g l)]", "stride_length D [l]"]
    page.screenshot(path=str(SHOTS / "sweep_map.png"), full_page=True)


def test_walking_wins_at_low_speed_running_at_high_speed_and_the_boundary_lies_between(vmap, watched):
    # Srinivasan & Ruina 2006 (fig. 2) for the springless biped under C_w:
    # walking at V = 0.2 for every D here, running at V = 1.8 for every D
    # here (the reduced 7 × 7 map of the README: running everywhere at V ≥ 1.7)
    w, page = open_map(watched, vmap)
    by_v: dict[float, set[str]] = {}
    for _, cls, v, _ in cells(page):
        by_v.setdefault(v, set()).add(cls)
    assert by_v[SPEEDS[0]] == {"walk"}, by_v
    assert by_v[SPEEDS[-1]] <= RUNNING, by_v
    # the interpolated boundary is drawn, and every vertex of it lies
    # strictly between the slowest and the fastest speed
    boundary = page.evaluate("sweepMap.data.slices[0].boundary")
    assert boundary, "no walk–run boundary"
    for seg in boundary:
        for x, y in seg:
            assert SPEEDS[0] < x < SPEEDS[-1], seg
            assert STRIDES[0] <= y <= STRIDES[-1], seg
    assert page.locator("#boundary").get_attribute("d").startswith("M")
    assert page.locator("#contours path.contour").count() >= 1


def test_hover_shows_the_rows_numbers(vmap, watched):
    w, page = open_map(watched, vmap)
    for pid in [vmap.ids[0], vmap.ids[len(vmap.ids) // 2], vmap.ids[-1]]:
        win = vmap.winners[pid]
        page.locator(f'#map rect.cell[data-id="{pid}"]').hover()
        tip = page.locator("#tip")
        assert tip.is_visible()
        text = tip.inner_text()
        assert pid in text
        assert f"V [√(g l)]\t{float(win['speed']):g}" in text.replace(" \t", "\t"), text
        assert win["gait_class"] in text and win["structure"] in text
        label = "minimised cost (exact)" if win["cost_formulation"] == "exact" else "minimised cost (smoothed"
        assert label in text and fmt4(float(win["cost"])) in text, text
        assert "exact metabolic cost" in text and fmt4(float(win["metabolic_cost"])) in text, text
        assert fmt4(float(win["cost_of_transport"])) in text, text
        assert win["status"] in text
        assert ("warm" if win["warm"] == "true" else "cold") in text
    page.mouse.move(2, 2)
    assert not page.locator("#tip").is_visible()
    assert w.errors == [], w.errors


def test_click_loads_the_gait_of_that_cells_speed_and_stride(vmap, watched):
    w, page = open_map(watched, vmap)
    for pid in [vmap.ids[0], vmap.ids[-1]]:
        win = vmap.winners[pid]
        page.locator(f'#map rect.cell[data-id="{pid}"]').click()
        frame_el = page.locator("#gait-frame")
        assert frame_el.is_visible()
        frame = page.frame_locator("#gait-frame")
        handle = frame_el.element_handle().content_frame()
        handle.wait_for_function("window.gaitViewer !== undefined && gaitViewer.data.speed !== undefined")
        got = handle.evaluate("[gaitViewer.data.speed, gaitViewer.data.stride_length, gaitViewer.data.structure]")
        assert got[0] == float(win["speed"]) and got[1] == float(win["stride_length"]), (pid, got)
        assert got[2] == win["structure"]
        assert frame.locator("#stage").is_visible()
        assert page.locator(f'#map rect.cell.selected[data-id="{pid}"]').count() == 1
        assert pid in page.locator("#details").inner_text()
    page.wait_for_timeout(300)
    page.screenshot(path=str(SHOTS / "sweep_map_clicked.png"), full_page=True)
    assert w.errors == [], w.errors
    assert w.failed == [], w.failed


def test_the_map_works_from_the_keyboard(vmap, watched):
    """One cell is in the tab order; arrow keys move along the grid (right:
    next speed, up: next stride), focus shows the tooltip, Enter opens the
    gait of the focused point."""
    w, page = open_map(watched, vmap)
    focused = "document.activeElement && [document.activeElement.dataset.id, +document.activeElement.dataset.x, +document.activeElement.dataset.y]"
    assert page.locator("#map rect.cell[tabindex='0']").count() == 1
    page.locator("#map rect.cell[tabindex='0']").focus()
    pid, x0, y0 = page.evaluate(focused)
    assert (x0, y0) == (min(SPEEDS), min(STRIDES))
    assert page.locator("#tip").is_visible() and pid in page.locator("#tip").inner_text()
    page.keyboard.press("ArrowRight")
    pid1, x1, y1 = page.evaluate(focused)
    assert (x1, y1) == (SPEEDS[1], y0) and pid1 != pid
    page.keyboard.press("ArrowUp")
    pid2, x2, y2 = page.evaluate(focused)
    assert (x2, y2) == (SPEEDS[1], STRIDES[1])
    assert pid2 in page.locator("#tip").inner_text()
    # the roving tab stop followed the focus
    assert page.locator("#map rect.cell[tabindex='0']").get_attribute("data-id") == pid2
    # at the grid's edge a key does nothing
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")
    assert page.evaluate(focused)[1:] == [SPEEDS[0], STRIDES[1]]
    pid3 = page.evaluate(focused)[0]
    page.keyboard.press("Enter")
    handle = page.locator("#gait-frame").element_handle().content_frame()
    handle.wait_for_function("window.gaitViewer !== undefined && gaitViewer.data.speed !== undefined")
    v, d = handle.evaluate("[gaitViewer.data.speed, gaitViewer.data.stride_length]")
    assert (v, d) == (SPEEDS[0], STRIDES[1])
    assert page.locator(f'#map rect.cell.selected[data-id="{pid3}"]').count() == 1
    page.keyboard.press("Escape")
    assert not page.locator("#tip").is_visible()
    assert w.errors == [], w.errors


def test_a_missing_gait_file_and_a_missing_point_are_shown_not_hidden(vmap, root, watched):
    d = root / "broken"
    shutil.copytree(vmap.dir, d)
    lost_gait, lost_point = vmap.ids[1], vmap.ids[4]
    (d / "gaits" / f"{lost_gait}.json").unlink()
    lines = (d / "points.csv").read_text().splitlines()
    (d / "points.csv").write_text("\n".join(l for l in lines if not l.startswith(lost_point + ",")) + "\n")
    r = run(["view", d])
    assert r.returncode == 0, r.stderr
    assert f"{lost_gait}.json" in r.stderr and lost_point in r.stderr
    w = watched(viewport=(1280, 1000))
    page = w.open((d / "map.html").as_uri())
    page.wait_for_function("window.sweepMap !== undefined")
    banner = page.locator("#problems").inner_text()
    assert f"{lost_gait}.json" in banner
    assert f"1 of {len(SPEEDS) * len(STRIDES)} grid points have no row" in banner and lost_point in banner
    assert page.locator(f'#map rect.cell.missing[data-id="{lost_point}"]').count() == 1
    assert "missing" in page.locator("#legend").inner_text()
    page.locator(f'#map rect.cell[data-id="{lost_gait}"]').click()
    msg = page.locator("#gait-msg")
    assert msg.is_visible() and f"{lost_gait}.json" in msg.inner_text()
    assert not page.locator("#gait-frame").is_visible()
    page.locator(f'#map rect.cell[data-id="{lost_point}"]').click()
    assert "no row in points.csv" in msg.inner_text()
    page.screenshot(path=str(SHOTS / "sweep_map_broken.png"), full_page=True)
    assert w.errors == [], w.errors


def test_free_stride_curve_shows_cot_per_class_and_the_optimal_stride(curve, watched):
    w, page = open_map(watched, curve)
    assert w.errors == [], w.errors
    # the winner strip: one cell per speed with the table's winning class
    got = cells(page)
    assert len(got) == 4
    for pid, cls, v, _ in got:
        win = curve.winners.get(pid)
        assert cls == (win["gait_class"] if win else "failed"), pid
    # one COT curve per class that converged somewhere
    classes = {r["gait_class"] for r in curve.rows if r["status"] in ("converged", "acceptable") and r["gait_class"]}
    drawn = set(page.eval_on_selector_all("#map polyline.curve", "els => els.map(e => e.dataset.class)"))
    assert drawn == classes
    # the optimal stride chart, and a click on its dot loads that point's gait
    # at the optimal D of the table
    dots = page.locator("#stride circle.dot")
    assert dots.count() == len(curve.winners)
    pid = curve.ids[-1]
    page.locator(f'#stride circle.dot[data-id="{pid}"]').click()
    handle = page.locator("#gait-frame").element_handle().content_frame()
    handle.wait_for_function("window.gaitViewer !== undefined && gaitViewer.data.speed !== undefined")
    v, d = handle.evaluate("[gaitViewer.data.speed, gaitViewer.data.stride_length]")
    win = curve.winners[pid]
    assert v == float(win["speed"])
    assert abs(d - float(win["optimal_stride_length"])) <= 1e-12 * max(1.0, d)
    page.wait_for_timeout(300)
    page.screenshot(path=str(SHOTS / "sweep_cot_curve.png"), full_page=True)
    assert w.errors == [], w.errors


def test_rings_mark_where_the_exact_cost_ranks_another_class_first(root, watched):
    # A smoothed (eps = 0.01) run of the k = 16 preset on a 9 x 7 grid, kept
    # as test data: there the class of least exact cost is the objective
    # winner's at only 24 of 63 points. The map must show where. On the
    # exact atlas maps (k = 500, springless) the winner is the least exact
    # cost everywhere: no ring.
    k16 = atlas(root, "springy_k16_smoothed", ROOT / "tests" / "data" / "sweeps")
    expected = least_exact_other(k16)
    assert len(k16.ids) == 63 and len(expected) == 63 - 24, len(expected)
    assert "63 points in all have no gait page" in k16.stderr  # one summary, not 63 lines
    w, page = open_map(watched, k16)
    assert w.errors == [], w.errors
    rings = page.eval_on_selector_all("#map circle.exact-other", "els => els.map(e => [e.dataset.id, e.dataset.exactClass])")
    assert dict(rings) == expected and len(rings) == len(expected)
    legend = page.locator("#legend").inner_text()
    assert "exact cost ranks another class first" in legend and f"{len(expected)} points" in legend
    pid = sorted(expected)[0]
    page.locator(f'#map circle.exact-other[data-id="{pid}"]').hover()
    text = page.locator("#tip").inner_text()
    assert pid in text and "least exact cost" in text and expected[pid] in text, text
    banner = page.locator("#problems").inner_text()
    assert banner.count("cannot read") == 0 and "gaits/ does not exist" in banner, banner
    # no path of the machine that built the page: the copy's parent dir
    # appears nowhere in it (paths are relative to the sweep directory)
    assert str(k16.dir.parent) not in page.content()
    page.screenshot(path=str(SHOTS / "sweep_map_exact_rings.png"), full_page=True)
    for name in ["springy_k500_map", "springless_cw_map"]:
        s = atlas(root, name)
        assert least_exact_other(s) == {}, name
        w, page = open_map(watched, s)
        assert page.locator("#map circle.exact-other").count() == 0, name
        assert "exact cost ranks" not in page.locator("#legend").inner_text()


LETTERS = {"walk": "W", "pendular_run": "P", "run": "R", "grounded_run": "G", "skip": "S", "gallop": "Ga", "hop": "H", "other": "?"}


def is_round_step(ticks: list[float]) -> bool:
    """Evenly spaced by 1, 2 or 5 times a power of ten, each a multiple of it."""
    steps = [b - a for a, b in zip(ticks, ticks[1:])]
    if len(steps) < 1 or max(steps) - min(steps) > 1e-9 * max(steps):
        return False
    e = math.floor(math.log10(steps[0]))
    m = steps[0] / 10**e
    return any(abs(m - k) < 1e-9 for k in (1, 2, 5, 10)) and all(abs(t / steps[0] - round(t / steps[0])) < 1e-9 for t in ticks)


def test_contours_labelled_on_every_piece_letters_mark_classes_round_ticks(root, watched):
    # the k = 16 atlas map: many contour pieces at log-spaced levels, the
    # map on which the labels used to overprint
    k16 = atlas(root, "springy_k16_map")
    w, page = open_map(watched, k16)
    settle(page)
    got = page.evaluate("sweepMap.contourLabels()")
    pieces = page.evaluate("sweepMap.data.slices[0].contours.reduce((n, c) => n + c.pieces.length, 0)")
    assert pieces >= 5 and got["pieces"] == pieces, (got, pieces)
    # every piece long enough to hold its label has one (none overprint:
    # test_responsive checks every text of the map at two widths)
    assert got["labelled"] + got["too_short"] == pieces, got
    assert got["labelled"] >= pieces // 2 and got["blocked"] == [], got
    assert page.locator("#contour-note").is_hidden()
    # each label names a point on a piece of its own level (within 1 px of
    # its stroke): where it sits, or where its leader starts when crowded
    # lines moved it off; and it reads that level
    far = page.evaluate("""() => {
      const d = sweepMap.data.slices[0], root = document.getElementById('map');
      const bad = [];
      for (const t of root.querySelectorAll('#contour-labels text')) {
        const c = d.contours.find(c => String(c.level) === t.dataset.level);
        const [x, y] = t.dataset.anchor.split(',').map(Number);
        const moved = x !== +t.getAttribute('x') || y !== +t.getAttribute('y');
        if (moved && !root.querySelector('#contour-labels line.leader[x1="' + x.toFixed(1) + '"][y1="' + y.toFixed(1) + '"]')) bad.push('no leader ' + t.dataset.level);
        const path = root.querySelector('#contours path[data-level="' + t.dataset.level + '"]');
        const on = path && path.isPointInStroke ? (() => { const p = root.createSVGPoint(); p.x = x; p.y = y;
          const w0 = path.style.strokeWidth; path.style.strokeWidth = '2px'; const r = path.isPointInStroke(p); path.style.strokeWidth = w0; return r; })() : false;
        if (!c || !on || Number(t.textContent) !== c.level) bad.push(t.dataset.level + '@' + x + ',' + y);
      }
      return bad;
    }""")
    assert far == [], far
    # letters: every letter shown is its cell's class, and at this width
    # most cells show one
    classes = {pid: cls for pid, cls, _, _ in cells(page)}
    letters = page.eval_on_selector_all(
        "#cell-letters text", "els => els.filter(e => getComputedStyle(e).display !== 'none').map(e => [e.dataset.id, e.textContent])")
    assert letters and all(LETTERS[classes[pid]] == t for pid, t in letters), letters[:5]
    assert len(letters) >= 0.7 * len(classes), (len(letters), len(classes))
    legend = page.eval_on_selector_all("#legend svg text", "els => els.map(e => e.textContent)")
    assert set(LETTERS[c] for c in set(classes.values()) if c in LETTERS) <= set(legend), legend
    # round ticks on both axes
    ticks = page.eval_on_selector_all("#map .axis text:not(.axis-title)", "els => els.map(e => [+e.getAttribute('x'), +e.getAttribute('y'), +e.textContent])")
    ys = sorted({y for _, y, _ in ticks})
    x_ticks = [v for _, y, v in ticks if y == ys[-1]]
    y_ticks = sorted(v for x, y, v in ticks if y != ys[-1])
    assert len(x_ticks) >= 3 and is_round_step(x_ticks), x_ticks
    assert len(y_ticks) >= 3 and is_round_step(y_ticks), y_ticks
    # the contours can be turned off, and on again
    page.uncheck("#show-contours")
    assert not page.locator("#contours").is_visible() and not page.locator("#contour-labels").is_visible()
    page.check("#show-contours")
    assert page.locator("#contours").is_visible()
    assert w.errors == [], w.errors


def test_a_third_axis_gives_one_phase_diagram_per_value_and_smaller_smoothing_costs_less(slices, watched):
    w, page = open_map(watched, slices)
    assert w.errors == [], w.errors
    options = page.eval_on_selector_all("#slice option", "els => els.map(e => e.textContent)")
    assert len(options) == 2 and options[0].endswith("smoothing = 0.01") and options[1].endswith("smoothing = 0.001"), options
    assert page.locator("#slice-row").is_visible()
    shown: dict[tuple[float, float, float], str] = {}
    for i, eps in enumerate([0.01, 0.001]):
        page.select_option("#slice", str(i))
        got = cells(page)
        assert len(got) == 6
        for pid, cls, v, d in got:
            win = slices.winners[pid]
            # the cell of this slice is the point with this slice's ε
            assert float(win["smoothing"]) == eps and (float(win["speed"]), float(win["stride_length"])) == (v, d)
            assert cls == win["gait_class"], (pid, cls)
            shown[(v, d, eps)] = pid
    # [P]+ ≈ (P + √(P² + ε²))/2 is increasing in ε and ≥ [P]+ for every
    # trajectory, so the least smoothed cost cannot rise as ε falls and
    # stays above the exact cost, by a gap that shrinks with ε for one gait
    # (1e-6 rel covers the solver tolerance); where the winning class
    # changes with ε (at V = 1.0, D = 0.8 a run at 0.01, a walk at 0.001)
    # the two gaps belong to different gaits. Walking at V = 0.2, running
    # at 1.8 in both.
    for v in [0.2, 1.0, 1.8]:
        for d in [0.8, 1.6]:
            coarse, fine = (slices.winners[shown[(v, d, e)]] for e in (0.01, 0.001))
            c1, c2 = float(coarse["cost"]), float(fine["cost"])
            m1, m2 = float(coarse["metabolic_cost"]), float(fine["metabolic_cost"])
            assert c2 <= c1 * (1 + 1e-6), (v, d, c1, c2)
            assert c1 >= m1 * (1 - 1e-9) and c2 >= m2 * (1 - 1e-9), (v, d)
            if coarse["gait_class"] == fine["gait_class"]:
                assert c2 - m2 < c1 - m1, (v, d)
    for e in (0.01, 0.001):
        assert slices.winners[shown[(0.2, 0.8, e)]]["gait_class"] == "walk"
        assert slices.winners[shown[(1.8, 1.6, e)]]["gait_class"] in RUNNING
    page.screenshot(path=str(SHOTS / "sweep_map_slices.png"), full_page=True)
