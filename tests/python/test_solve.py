"""gaitopt.solve against `gaitopt solve --json`, the Gait object, and the
errors of bad fields."""

from __future__ import annotations

import json
import threading
import time
import typing
from pathlib import Path

import numpy as np
import pytest

import gaitopt
from conftest import QUICK, ROOT, assert_same, cli_json, run_cli


def test_solve_equals_the_cli_json(cli: Path, tmp_path: Path) -> None:
    gait = gaitopt.solve(**QUICK, threads=1, progress=False)
    ref = cli_json(
        tmp_path, "--speed", "0.4", "--stride", "1.2", "--intervals", "24", "--starts", "2",
        "--threads", "1",
    )
    assert_same(gait.to_dict(), ref)
    # the same keys, in the same order: the same serialiser wrote both
    assert list(json.loads(gait.to_json())) == list(ref)


def test_model_dict_free_stride_and_aliases_equal_the_flags(cli: Path, tmp_path: Path) -> None:
    gait = gaitopt.solve(
        V=0.5,
        D="free",
        model={"kind": "springy-telescoping", "stiffness": 20},
        fmax=2.5,
        intervals=16,
        starts=1,
        structure="s1 d s2 d",
        threads=1,
        progress=False,
    )
    ref = cli_json(
        tmp_path, "--speed", "0.5", "--stride", "free", "--model", "springy-telescoping",
        "--stiffness", "20", "--fmax", "2.5", "--intervals", "16", "--starts", "1",
        "--structure", "s1 d s2 d", "--threads", "1",
    )
    assert_same(gait.to_dict(), ref)
    assert gait.free_stride["free"] is True
    assert gait.spec["model"]["stiffness"] == 20


def test_config_path_with_fields_equals_the_cli(cli: Path, tmp_path: Path) -> None:
    config = ROOT / "config" / "cases" / "fig04d_run.toml"
    gait = gaitopt.solve(config=config, intervals=20, starts=1, threads=1, progress=False)
    ref = cli_json(tmp_path, "--config", str(config), "--intervals", "20", "--starts", "1",
                   "--threads", "1")
    assert_same(gait.to_dict(), ref)
    assert gait.gait_class == ref["gait_class"]
    assert gait.spec["meta"]["name"] == "fig04d_run"  # solver settings keep the preset


def test_gait_attributes_come_from_the_json() -> None:
    gait = gaitopt.solve(**QUICK, progress=False)
    doc = gait.to_dict()
    for key, value in doc.items():
        assert gaitopt.Gait.__dict__.get(key) is None or key in ("samples",)
        if key == "samples":
            continue
        assert getattr(gait, key) == value, key
        assert gait[key] == value
    assert set(gait.keys()) == set(doc)
    assert isinstance(gait.samples["t"], np.ndarray)
    assert gait.samples.keys() == doc["samples"].keys()
    for k, v in doc["samples"].items():
        assert np.array_equal(gait.samples[k], np.asarray(v))
    df = gait.to_pandas()
    assert list(df.columns) == list(doc["samples"])
    assert len(df) == len(doc["samples"]["t"])
    assert gait.metabolic_cost > 0 and gait.gait_class and gait.structure and gait.phases
    # the default work cost is solved exactly: the minimised cost is the
    # metabolic cost, and the objective adds only the control regularisation
    assert gait.cost_formulation == "exact" and gait.cost_smoothing == 0
    assert gait.cost == gait.metabolic_cost
    assert gait.objective == pytest.approx(gait.cost + gait.regularization, rel=1e-12)
    assert gait.free_stride is None  # a fixed D: no such key, the attribute is None
    assert "Gait" in repr(gait)


def test_stub_declares_only_real_keys() -> None:
    # every attribute declared on Gait (for type checkers) is a key of the
    # JSON; a key the JSON gains is an attribute anyway (test above)
    gait = gaitopt.solve(**QUICK, progress=False)
    declared = set(typing.get_type_hints(gaitopt.Gait))
    stale = declared - set(gait.keys()) - {"free_stride"}
    assert not stale, f"Gait declares keys the JSON lacks: {sorted(stale)}"


def test_smoothed_cost_is_named(cli: Path, tmp_path: Path) -> None:
    gait = gaitopt.solve(**QUICK, smoothing=0.01, threads=1, progress=False)
    assert gait.cost_formulation == "smoothed" and gait.cost_smoothing == 0.01
    assert gait.cost != gait.metabolic_cost
    ref = cli_json(tmp_path, "--speed", "0.4", "--stride", "1.2", "--intervals", "24",
                   "--starts", "2", "--smoothing", "0.01", "--threads", "1")
    assert_same(gait.to_dict(), ref)


def test_native_stub_matches_the_module() -> None:
    import ast

    from gaitopt import _native

    stub = ast.parse((Path(gaitopt.__file__).parent / "_native.pyi").read_text())
    declared = {n.name: [a.arg for a in n.args.args] for n in stub.body
                if isinstance(n, ast.FunctionDef)}
    public = {n for n in dir(_native) if not n.startswith("_") and callable(getattr(_native, n))}
    assert set(declared) == public
    for name, args in declared.items():
        sig = getattr(_native, name).__text_signature__  # "(config, fields, threads=None, ...)"
        names = [a.split("=")[0].strip() for a in sig.strip("()").split(",") if a.strip()]
        assert names == args, (name, names, args)


def test_repr_html_is_the_viewer_page_in_an_iframe(cli: Path, tmp_path: Path) -> None:
    gait = gaitopt.solve(**QUICK, progress=False)
    (tmp_path / "g.json").write_text(gait.to_json())
    run_cli("view", str(tmp_path / "g.json"), "-o", str(tmp_path / "g.html"), "--quiet")
    page = (tmp_path / "g.html").read_text()
    assert gait.to_html() == page
    html = gait._repr_html_()
    assert html.startswith("<iframe srcdoc=\"")
    import html as h

    inner = html.split('srcdoc="', 1)[1].split('" style=', 1)[0]
    assert h.unescape(inner) == page
    assert "<script" not in html  # escaped: it runs inside the frame only
    # a CLI file reads back to the same gait
    again = gaitopt.Gait.from_json(tmp_path / "g.json")
    assert again.to_json() == gait.to_json()


@pytest.mark.parametrize(
    "fields, named",
    [
        ({"speeed": 0.5}, "speeed"),
        ({"intervals": 2}, "intervals"),
        ({"intervals": "many"}, "intervals"),
        ({"model": "wheel"}, "model"),
        ({"model": {"kind": "telescoping", "springiness": 3}}, "model.springiness"),
        ({"speed": None}, "speed"),
        ({"stride_length": -1.0}, "stride_length"),
        ({"max_leg_force": [1, 2]}, "max_leg_force"),
    ],
)
def test_a_bad_field_raises_value_error_naming_it(fields: dict, named: str) -> None:
    with pytest.raises(ValueError) as e:
        gaitopt.solve(**fields, progress=False)
    assert named in str(e.value)


def test_value_error_says_what_the_cli_says(cli: Path) -> None:
    for flag, value in [("--intervals", "2"), ("--speed", "12"), ("--model", "wheel")]:
        p = run_cli("solve", flag, value, "--quiet", check=False)
        assert p.returncode == 2, p.stderr
        cli_message = p.stderr.strip().splitlines()[-1].removeprefix("error: ")
        field = flag.removeprefix("--")
        arg = int(value) if value.isdigit() else value
        with pytest.raises(ValueError) as e:
            gaitopt.solve(**{field: arg}, progress=False)
        assert str(e.value) == cli_message


def test_bad_search_options() -> None:
    with pytest.raises(ValueError, match="threads"):
        gaitopt.solve(**QUICK, threads=0, progress=False)


def test_spec_warnings_are_python_warnings() -> None:
    config = ROOT / "config" / "cases" / "fig15_springy_walk.toml"
    with pytest.warns(gaitopt.SpecWarning, match="stiffness"):
        spec = gaitopt.problem_spec(config=config, model="telescoping")
    assert spec["model"] in ("telescoping", {"kind": "telescoping"})


def test_no_gait_is_an_exception() -> None:
    # a leg force bound below body weight: no periodic gait exists
    with pytest.raises(gaitopt.NoGaitError) as e:
        gaitopt.solve(**{**QUICK, "starts": 1}, max_leg_force=0.5, progress=False)
    assert e.value.status in ("infeasible", "not_converged")


def test_solve_releases_the_gil() -> None:
    # another Python thread keeps running during the solve: it stamps the
    # time every 5 ms. A solve holding the GIL would stop it for the whole
    # solve (one gap as long as the solve); released, its gaps stay short.
    stamps: list = []
    done = threading.Event()

    def tick() -> None:
        while not done.is_set():
            stamps.append(time.monotonic())
            time.sleep(0.005)

    t = threading.Thread(target=tick)
    t.start()
    time.sleep(0.05)
    t0 = time.monotonic()
    try:
        gaitopt.solve(speed=0.4, stride_length=1.2, intervals=120, threads=1, progress=False)
    finally:
        t1 = time.monotonic()
        done.set()
        t.join()
    during = [x for x in stamps if t0 <= x <= t1]
    gaps = [b - a for a, b in zip([t0, *during], [*during, t1])]
    elapsed = t1 - t0
    print(f"\nsolve {elapsed:.2f} s: {len(during)} ticks, longest gap {1e3 * max(gaps):.1f} ms")
    assert elapsed > 0.3, "the solve is too quick to tell"
    assert len(during) >= 10 and max(gaps) < elapsed / 3, (len(during), max(gaps), elapsed)


def test_progress_bar_runs(capsys: pytest.CaptureFixture[str]) -> None:
    gaitopt.solve(**QUICK, progress=True)
    err = capsys.readouterr().err
    assert "Traceback" not in err
