"""The gait viewer in a real headless browser (Debian's chromium): for figs
4a (walking), 4d (running), 11 (kneed) and 14 (springy), the page from
`gaitopt view` loads from file:// cleanly, animates, shows the JSON's data
and phases, and draws legs, springs, knees and forces to scale."""

from __future__ import annotations

import io
import json
import math
import time

import pytest
from PIL import Image, ImageChops

from conftest import SHOTS, run, WORK, ROOT


def phase_at(data, t):
    """The JSON's phase at stride time t: start <= t < start + duration."""
    for p in data["phases"]:
        if p["start"] <= t < p["start"] + p["duration"]:
            return p["kind"]
    return data["phases"][-1]["kind"]


def stage_png(page) -> Image.Image:
    return Image.open(io.BytesIO(page.locator("#stage").screenshot())).convert("RGB")


def svg_texts(page, sel: str) -> list[str]:
    return page.eval_on_selector_all(f"{sel} svg text", "els => els.map(e => e.textContent)")


def changed_pixels(a: Image.Image, b: Image.Image) -> int:
    hist = ImageChops.difference(a, b).convert("L").histogram()
    return sum(hist) - hist[0]


def test_page_loads_from_file_url_with_no_errors_and_no_requests_but_itself(case, watched):
    w = watched()
    page = w.open(case.url)
    page.wait_for_function("window.gaitViewer !== undefined")
    assert w.errors == [], w.errors
    assert w.failed == [], w.failed
    assert w.requests == [case.url], w.requests  # nothing fetched: self-contained
    assert case.html_path.stat().st_size < 1_500_000
    # the header carries the case, the exact metabolic cost and the structure
    head = page.locator("#head").inner_text()
    assert case.preset in head
    assert case.data["structure"] in head
    assert "metabolic cost" in head.lower()
    # the formulation the gait was solved in, from its own JSON
    if case.data["cost_formulation"] == "exact":
        assert "solved: exact cost" in head, head
    else:
        assert f"solved: smoothed cost (ε = {case.data['cost_smoothing']:g})" in head, head
    assert page.locator("#status-badge").inner_text() == "solver: " + case.data["status"]
    page.screenshot(path=str(SHOTS / f"{case.preset}.png"), full_page=True)


def test_animation_moves_while_playing_and_is_still_while_paused(case, watched):
    w = watched()
    page = w.open(case.url)
    page.evaluate("gaitViewer.setTime(0.05 * gaitViewer.period)")
    page.evaluate("gaitViewer.play()")
    page.wait_for_timeout(100)
    a = stage_png(page)
    time.sleep(0.5)
    b = stage_png(page)
    assert page.evaluate("gaitViewer.isPlaying()")
    assert changed_pixels(a, b) > 200, "the figure did not move while playing"
    # 1x is real time for a 1 m leg: a second is sqrt(9.81) = 3.13 time units
    # (less if frames were late, as on a loaded machine: a frame advances at
    # most 0.1 s of wall time). The clock wraps every 3 periods, so the
    # window must stay shorter than that: measured without screenshots, and
    # again if a loaded machine stretched it past half a loop
    loop = 3 * case.data["period"]
    for _ in range(3):
        t0, w0 = page.evaluate("[gaitViewer.time(), performance.now()]")
        time.sleep(0.3)
        t1, w1 = page.evaluate("[gaitViewer.time(), performance.now()]")
        advanced = (t1 - t0) % loop
        expected = (w1 - w0) / 1000 * math.sqrt(9.81)
        if expected < 0.5 * loop:
            break
    assert expected < 0.5 * loop, f"a 0.3 s window took {expected / math.sqrt(9.81):.2f} s three times"
    assert 0.05 * expected < advanced < 1.05 * expected + 0.05, (advanced, expected)
    page.evaluate("gaitViewer.pause()")
    page.wait_for_timeout(100)
    c = stage_png(page)
    tc = page.evaluate("gaitViewer.time()")
    time.sleep(0.5)
    d = stage_png(page)
    assert page.evaluate("gaitViewer.time()") == tc
    assert changed_pixels(c, d) == 0, "the figure changed while paused"
    b.save(SHOTS / f"{case.preset}-stage.png")
    assert w.errors == [], w.errors


def test_samples_read_back_equal_the_json(case, watched):
    page = watched().open(case.url)
    samples = page.evaluate("gaitViewer.samples")
    assert samples == case.data["samples"]  # exact: the same doubles
    assert page.evaluate("gaitViewer.phases") == case.data["phases"]
    # the interpolated state at a sample time is that sample
    s = case.data["samples"]
    n = len(s["t"])
    for i in (1, n // 3, n // 2, n - 3):
        if s["t"][i + 1] == s["t"][i] or s["t"][i - 1] == s["t"][i]:
            continue
        st = page.evaluate(f"gaitViewer.stateAt({s['t'][i]!r})")
        for key in ("x", "y", "vx", "vy"):
            assert st[key] == pytest.approx(s[key][i], abs=1e-12), key
        assert st["force"] == pytest.approx([s["leg_force_1"][i], s["leg_force_2"][i]], abs=1e-12)


def test_phase_label_equals_the_json_phase(case, watched):
    w = watched()
    page = w.open(case.url)
    T = case.data["period"]
    checked = 0
    for p in case.data["phases"]:
        if p["duration"] < 0.01 * T:
            continue
        for stride in (0, 1):
            t = p["start"] + 0.37 * p["duration"]
            page.evaluate(f"gaitViewer.setTime({stride * T + t!r})")
            label = page.locator("#phase-label")
            assert label.inner_text() == phase_at(case.data, t) == p["kind"]
            assert label.get_attribute("data-phase") == p["kind"]
            assert page.evaluate(f"gaitViewer.phaseAt({t!r})") == p["kind"]
            checked += 1
    assert checked >= 4
    assert w.errors == [], w.errors  # e.g. an SVG attribute set to NaN


def test_leg_power_is_force_times_leg_rate(case, watched):
    page = watched().open(case.url)
    s = case.data["samples"]
    power = page.evaluate("gaitViewer.derived.legPower")
    feet = case.data["foot_positions"]
    D = case.data["stride_length"]
    for k in (0, 1):
        F, L = s[f"leg_force_{k + 1}"], s[f"leg_length_{k + 1}"]
        for i in range(len(s["t"])):
            if L[i] <= 0:
                assert power[k][i] == 0
                continue
            xc = min((feet[k] + j * D for j in range(-2, 3)),
                     key=lambda c: abs(math.hypot(s["x"][i] - c, s["y"][i]) - L[i]))
            ldot = ((s["x"][i] - xc) * s["vx"][i] + s["y"][i] * s["vy"][i]) / L[i]
            assert power[k][i] == pytest.approx(F[i] * ldot, abs=1e-9)
    # over a stride the legs' positive work is the integral of [P]+ (trapezoid)
    t = s["t"]
    wp = sum(0.5 * (max(p[i], 0) + max(p[i + 1], 0)) * (t[i + 1] - t[i]) for p in power for i in range(len(t) - 1))
    assert wp == pytest.approx(case.data["leg_positive_work"], rel=0.05, abs=2e-3)


def test_plots_have_phase_bands_cursor_and_units(case, watched):
    w = watched()
    page = w.open(case.url)
    ids = page.eval_on_selector_all(".plot", "els => els.map(e => e.id)")
    expected = (["plot-force", "plot-power", "plot-height", "plot-leg-length"]
                + (["plot-spring-power", "plot-force-compression"] if case.key == "springy" else [])
                + (["plot-knee-moment", "plot-knee-angle"] if case.key == "kneed" else []))
    assert ids == expected
    bands = page.eval_on_selector_all("#plot-force rect[fill]:not([fill=none])", "els => els.length")
    assert bands == len(case.data["phases"])
    assert "stride time t (√(l/g))" in svg_texts(page, "#plot-force")
    assert "m g" in svg_texts(page, "#plot-force")
    if case.key == "kneed":
        assert "m g l" in svg_texts(page, "#plot-knee-moment")
        assert "degrees" in svg_texts(page, "#plot-knee-angle")
    # SI for a 1 m, 70 kg body: forces in N, the metabolic cost in J
    page.evaluate("gaitViewer.setUnits('si', 1.0, 70)")
    assert "stride time t (s)" in svg_texts(page, "#plot-force")
    if case.key == "kneed":
        assert "N·m" in svg_texts(page, "#plot-knee-moment")
    assert "N" in svg_texts(page, "#plot-force")
    assert "W" in svg_texts(page, "#plot-power")
    head = page.locator("#head").inner_text()
    assert "m/s" in head
    if case.data["cost_model"] == "work":
        mc = page.locator("#metabolic-cost").inner_text()
        assert mc.endswith(" J")
        assert float(mc.split()[0]) == pytest.approx(case.data["metabolic_cost"] * 70 * 9.81, rel=2e-3, abs=1e-3)
    # clicking a plot moves the animation to that time
    plot = page.locator("#plot-force svg")
    box = plot.bounding_box()
    plot.click(position={"x": box["width"] * (70 + 0.5 * (960 - 84)) / 960, "y": box["height"] / 2})
    assert page.evaluate("gaitViewer.strideTime()") == pytest.approx(0.5 * case.data["period"], rel=0.02)
    assert w.errors == [], w.errors  # e.g. an SVG attribute set to NaN


def _pts(attr: str) -> list[tuple[float, float]]:
    return [tuple(map(float, p.split(","))) for p in attr.split()]


def test_figure_draws_the_body_legs_and_forces_to_scale(case, watched):
    w = watched()
    page = w.open(case.url)
    geo = page.evaluate("gaitViewer.geometry")
    px, ground = geo["pxPerLeg"], geo["ground"]
    s = case.data["samples"]
    f1 = s["leg_force_1"]
    # the time of leg 1's peak force, away from a duplicated boundary sample
    i = max(range(1, len(f1) - 1), key=lambda j: f1[j] if s["t"][j - 1] < s["t"][j] < s["t"][j + 1] else -1)
    page.evaluate(f"gaitViewer.setTime({s['t'][i]!r})")
    com = (float(page.get_attribute("#com", "cx")), float(page.get_attribute("#com", "cy")))
    assert com[1] == pytest.approx(ground - s["y"][i] * px, abs=0.01)
    foot = (float(page.get_attribute("#foot-1", "cx")), float(page.get_attribute("#foot-1", "cy")))
    assert foot[1] == pytest.approx(ground)
    assert math.dist(foot, com) == pytest.approx(s["leg_length_1"][i] * px, abs=0.05)
    tip = tuple(map(float, page.get_attribute("#arrow-1", "d")[1:].split(" ")[0].split(",")))
    assert math.dist(tip, com) == pytest.approx(f1[i] * geo["forcePerBodyWeight"] * px, abs=0.05)
    if case.key == "springy":
        k = case.data["spec"]["model"]["stiffness"]
        spring = _pts(page.get_attribute("#spring-1", "points"))
        drawn = math.dist(spring[0], spring[-1]) / px
        assert drawn == pytest.approx(geo["springRest"] - f1[i] / k, abs=0.002)
        # compressed by F/k: near touchdown (small force) the spring is longer
        j = next(j for j in range(len(f1)) if s["leg_length_1"][j] > 0 and 0 < f1[j] < 0.2 * f1[i])
        page.evaluate(f"gaitViewer.setTime({s['t'][j]!r})")
        light = math.dist(*(_pts(page.get_attribute("#spring-1", "points"))[q] for q in (0, -1))) / px
        assert light - drawn == pytest.approx((f1[i] - f1[j]) / k, abs=0.002)
    if case.key == "kneed":
        # thigh + shank of ½ each; the knee sits ½ sin(α/2) off the foot–hip line
        a = s["knee_angle_1"]
        j = max(range(1, len(a) - 1), key=lambda q: a[q] if s["leg_length_1"][q] > 0 and s["t"][q - 1] < s["t"][q] < s["t"][q + 1] else -1)
        page.evaluate(f"gaitViewer.setTime({s['t'][j]!r})")
        leg = _pts(page.get_attribute("#leg-1", "points"))
        assert len(leg) == 3
        f, knee, hip = leg
        mid = ((f[0] + hip[0]) / 2, (f[1] + hip[1]) / 2)
        assert math.dist(mid, knee) / px == pytest.approx(0.5 * math.sin(a[j] / 2), abs=0.002)
        assert knee[0] > mid[0]  # the knee points forwards
        assert math.dist(f, knee) / px == pytest.approx(0.5, abs=0.01)
        assert math.dist(knee, hip) / px == pytest.approx(0.5, abs=0.01)
    assert w.errors == [], w.errors  # e.g. an SVG attribute set to NaN


def test_controls_step_speed_and_strides(case, watched):
    w = watched()
    page = w.open(case.url)
    s = case.data["samples"]["t"]
    page.evaluate("gaitViewer.setTime(0)")
    page.click("#step-fwd")
    assert page.evaluate("gaitViewer.time()") == next(t for t in s if t > 0)
    page.click("#step-fwd")
    page.click("#step-back")
    assert page.evaluate("gaitViewer.time()") == next(t for t in s if t > 0)
    page.eval_on_selector("#speed", "e => { e.value = '2'; e.dispatchEvent(new Event('input')); }")
    assert page.locator("#speed-out").inner_text() == "2.0×"
    page.evaluate("gaitViewer.setSpeed(0.01)")
    assert page.locator("#speed-out").inner_text() == "0.1×"
    # strides: the body advances by D per stride, feet repeat
    T, D = case.data["period"], case.data["stride_length"]
    page.select_option("#strides", "5")
    page.evaluate(f"gaitViewer.setTime({4 * T + 0.25 * T!r})")
    assert "stride 5 of 5" in page.locator("#clock").inner_text()
    st = page.evaluate("gaitViewer.current()")
    assert st["xw"] - st["x"] == pytest.approx(4 * D)
    page.click("#play")
    assert page.evaluate("gaitViewer.isPlaying()")
    page.keyboard.press("Space")
    assert not page.evaluate("gaitViewer.isPlaying()")
    assert w.errors == [], w.errors  # e.g. an SVG attribute set to NaN


def test_page_of_a_240_interval_gait_is_under_1_5_mb():
    sizes = {}
    for preset in ("fig04a_walk", "fig11_kneed_walk"):
        json_path = WORK / f"{preset}-240.json"
        html = WORK / f"{preset}-240.html"
        cfg = ROOT / "config" / "cases" / f"{preset}.toml"
        r = run(["solve", "--config", cfg, "--intervals", "240", "--starts", "1", "--quiet", "--json", json_path, "--html", html])
        assert r.returncode == 0, r.stderr
        sizes[preset] = html.stat().st_size
        assert sizes[preset] < 1_500_000
        # the same page from `gaitopt view` of the JSON carries the same data
        r = run(["view", json_path, "-o", WORK / f"{preset}-240-view.html"])
        assert r.returncode == 0, r.stderr
    print("page sizes at 240 intervals:", sizes)


def test_a_robot_gait_opens_in_that_robots_si_units(watched):
    """A gait solved for a robot (0.9 m leg, 30 kg) opens in SI for that
    robot, not for 1 m and 70 kg, with a rounded title; the toggle still
    goes to non-dimensional."""
    json_path, html_path = WORK / "robot-0.9m-30kg.json", WORK / "robot-0.9m-30kg.html"
    r = run(["solve", "--speed-mps", "1.0", "--stride-m", "1.2", "--leg-length-m", "0.9",
             "--body-mass-kg", "30", "--structure", "s1 d s2 d", "--intervals", "30", "--quiet",
             "--json", json_path])
    assert r.returncode == 0, r.stderr
    r = run(["view", json_path, "-o", html_path])
    assert r.returncode == 0, r.stderr
    data = json.loads(json_path.read_text())
    w = watched()
    page = w.open(html_path.as_uri())
    page.wait_for_function("window.gaitViewer !== undefined")
    assert w.errors == [], w.errors
    assert page.evaluate("gaitViewer.units()") == {"sys": "si", "l": 0.9, "m": 30}
    assert page.locator("input[name=units][value=si]").is_checked()
    assert page.locator("#leg-m").input_value() == "0.9"
    assert page.locator("#mass-kg").input_value() == "30"
    # V = v / sqrt(g l) = 1 / sqrt(9.81 * 0.9) = 0.33655: three decimals, not 17 digits
    title = page.locator("#title").inner_text()
    assert f"V = {data['speed']:.3f}" in title and "1.00 m/s" in title and "1.20 m" in title, title
    if data["cost_model"] == "work":
        mc = page.locator("#metabolic-cost").inner_text()
        assert mc.endswith(" J")
        assert float(mc.split()[0]) == pytest.approx(data["metabolic_cost"] * 30 * 9.81 * 0.9, rel=2e-3, abs=1e-3)
    page.evaluate("gaitViewer.setUnits('nd')")
    assert page.evaluate("gaitViewer.units().sys") == "nd"
    assert "stride time t (√(l/g))" in svg_texts(page, "#plot-force")


def test_the_papers_panels_body_height_leg_length_and_spring_power(case, watched):
    """y(t) and l(t) for every gait; for the springy fig. 14 (work-free) the
    muscle's power is a small part of the spring's, and the two add up to
    the leg's F l-dot sample by sample."""
    w = watched()
    page = w.open(case.url)
    texts = " ".join(svg_texts(page, "#plot-height") + svg_texts(page, "#plot-leg-length"))
    assert "Body height y" in texts and "Leg lengths l (stance)" in texts
    if case.key != "springy":
        assert page.locator("#plot-spring-power").count() == 0
        return
    d = page.evaluate("gaitViewer.derived")
    t = case.data["samples"]["t"]
    mus = spr = 0.0
    for k in range(2):
        for i in range(len(t) - 1):
            dt = t[i + 1] - t[i]
            m, s_, p = d["musclePower"][k][i], d["springPower"][k][i], d["legPower"][k][i]
            if m is None or s_ is None or math.isnan(m) or math.isnan(s_):
                continue  # off the ground
            assert m + s_ == pytest.approx(p, abs=1e-9)
            mus += abs(m) * dt
            spr += abs(s_) * dt
    assert spr > 0 and mus < 0.1 * spr, (mus, spr)
    assert "Force against leg compression" in " ".join(svg_texts(page, "#plot-force-compression"))
    assert page.locator("#plot-force-compression path.loop").count() == 2
    # work-free: the loop collapses onto the spring's line F = k (c − c₀)
    # from the touchdown compression c₀ (the muscle nearly isometric)
    smp, k = case.data["samples"], case.data["spec"]["model"]["stiffness"]
    on = [i for i, l in enumerate(smp["leg_length_1"]) if l > 0]
    ls = smp["leg_length_1"]
    touchdown = next(i for i in on if not ls[i - 1] > 0)  # cyclic: i = 0 looks at the last sample
    c0 = 1 - ls[touchdown]
    peak = max(smp["leg_force_1"][i] for i in on)
    worst = max(abs(smp["leg_force_1"][i] - k * (1 - smp["leg_length_1"][i] - c0)) for i in on)
    assert worst < 0.03 * peak, (worst, peak)
    assert w.errors == [], w.errors


def test_the_cost_is_named_by_its_integral_and_units(case, watched):
    """The work cost is C_w with its impulsive limits; fig. 11's ∫M² is named
    as the knee-moment integral with its units, without the work cost's
    limits."""
    w = watched()
    page = w.open(case.url)
    head = page.locator("#headline").inner_text()
    if case.data["cost_model"] == "work":
        assert "C_w = ∫ (b₁[P]⁺ + b₂[P]⁻) dt, in m g l" in head and "impulsive limits" in head, head
    else:
        assert case.key == "kneed" and case.data["cost_model"] == "force-power"
        assert "∫ |M|² dt (knee moment M), in (m g l)² √(l/g)" in head, head
        assert "impulsive limits" not in head, head
    assert w.errors == [], w.errors
