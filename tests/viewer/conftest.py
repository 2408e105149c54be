"""Fixtures of the viewer's browser tests: the release binary, the four
figure cases solved at 60 intervals and turned into pages by
`gaitopt view`, and Debian's chromium driven by Playwright."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
GAITOPT = TARGET / "release" / "gaitopt"
WORK = TARGET / "viewer-test"
SHOTS = TARGET / "viewer-screenshots"
CHROMIUM = os.environ.get("GAITOPT_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # deterministic pixels: without it a tile repainted in part while playing
    # can differ by a few anti-aliased pixels from its later full repaint, so
    # two screenshots of a paused (unchanged) page would not be identical
    "--disable-partial-raster",
]

# fig. 4a (walking), 4d (running), 11 (kneed), 14 (springy)
CASES = {
    "walk": "fig04a_walk",
    "run": "fig04d_run",
    "kneed": "fig11_kneed_walk",
    "springy": "fig14_springy_work_free",
}
INTERVALS = "60"


def pytest_sessionstart(session):
    if not GAITOPT.exists():
        raise pytest.UsageError(f"{GAITOPT} missing: run `cargo build --release` first (tests/run.sh does)")
    if not Path(CHROMIUM).exists():
        raise pytest.UsageError(f"{CHROMIUM} missing: `apt-get install -y chromium` (.ci/run does)")
    shutil.rmtree(WORK, ignore_errors=True)
    WORK.mkdir(parents=True)
    SHOTS.mkdir(parents=True, exist_ok=True)


def run(args, **kw) -> subprocess.CompletedProcess:
    """Run gaitopt; the caller checks the exit code."""
    return subprocess.run([str(GAITOPT), *map(str, args)], capture_output=True, text=True, timeout=600, **kw)


class Case:
    def __init__(self, key: str, preset: str):
        self.key = key
        self.preset = preset
        self.json_path = WORK / f"{preset}.json"
        self.html_path = WORK / f"{preset}.html"
        cfg = ROOT / "config" / "cases" / f"{preset}.toml"
        r = run(["solve", "--config", cfg, "--intervals", INTERVALS, "--quiet", "--json", self.json_path])
        assert r.returncode == 0, f"solve {preset}: {r.stderr}"
        r = run(["view", self.json_path, "-o", self.html_path])
        assert r.returncode == 0, f"view {preset}: {r.stderr}"
        assert f"wrote {self.html_path}" in r.stdout, r.stdout
        self.data = json.loads(self.json_path.read_text())

    @property
    def url(self) -> str:
        return self.html_path.as_uri()


@pytest.fixture(scope="session")
def cases() -> dict[str, Case]:
    return {k: Case(k, p) for k, p in CASES.items()}


def settle(page) -> None:
    """Wait two animation frames: the page's legibility pass and label
    placement run on the frame after a load or resize."""
    page.wait_for_function("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))")


@pytest.fixture(scope="session")
def pages(cases) -> dict[str, str]:
    """One page of every kind, by name: the viewer page of each case, a
    reproduce gallery (figs 4a and 10a) and the map of the k = 16 sweep."""
    out = {f"viewer {k}": c.url for k, c in cases.items()}
    gallery = WORK / "pages-gallery"
    r = run(["reproduce", "4a", "10a", "--intervals", "40", "--out", gallery, "--quiet"])
    assert r.returncode == 0, r.stderr
    out["gallery"] = (gallery / "index.html").as_uri()
    sweep = WORK / "pages-sweep"
    shutil.rmtree(sweep, ignore_errors=True)
    shutil.copytree(ROOT / "tests" / "data" / "sweeps" / "springy_k16_smoothed", sweep)
    r = run(["view", sweep])
    assert r.returncode == 0, r.stderr
    out["sweep map"] = (sweep / "map.html").as_uri()
    return out


@pytest.fixture(params=list(CASES))
def case(request, cases) -> Case:
    return cases[request.param]


@pytest.fixture(scope="session")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


class Watched:
    """A page with every console message, page error and request recorded."""

    def __init__(self, browser, viewport=(1100, 900)):
        self.page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
        self.console: list[str] = []
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.failed: list[str] = []
        self.page.on("console", self._console)
        self.page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.on("requestfailed", lambda r: self.failed.append(f"{r.url}: {r.failure}"))

    def _console(self, m):
        self.console.append(f"{m.type}: {m.text}")
        if m.type in ("error", "warning", "assert"):
            self.errors.append(f"console {m.type}: {m.text}")

    def open(self, url: str):
        self.page.goto(url, wait_until="load")
        return self.page

    def close(self):
        self.page.close()


@pytest.fixture
def watched(browser):
    pages: list[Watched] = []

    def make(**kw) -> Watched:
        w = Watched(browser, **kw)
        pages.append(w)
        return w

    yield make
    for w in pages:
        w.close()
