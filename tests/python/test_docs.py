"""The Python examples of README.md (its "Python" section) and of
docs/src/python.md run as written, and the package's doctest holds."""

from __future__ import annotations

import doctest
import re
import subprocess
import sys
from pathlib import Path
from typing import List

import gaitopt
from conftest import ROOT, python_env

BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def python_blocks(text: str) -> List[str]:
    return BLOCK.findall(text)


def run_blocks(blocks: List[str], cwd: Path) -> str:
    # the examples name config/… relative to the top of the repository
    (cwd / "config").symlink_to(ROOT / "config")
    script = "\n".join(blocks) + "\n"
    p = subprocess.run([sys.executable, "-c", script], cwd=cwd, capture_output=True, text=True,
                       timeout=900, env=python_env())
    assert p.returncode == 0, f"exit {p.returncode}\n{script}\n{p.stderr}"
    assert "Traceback" not in p.stderr
    return p.stdout


def test_the_readme_example_runs(tmp_path: Path) -> None:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    blocks = python_blocks(section)
    assert len(blocks) == 1 and len(blocks[0].strip().splitlines()) == 5
    out = run_blocks(blocks, tmp_path)
    first = out.splitlines()[0].split()
    assert first[0] == "walk" and 0.05 < float(first[1]) < 0.07, out
    assert "walk" in out and "run" in out.split("\n", 1)[1], out


def test_the_docs_page_examples_run(tmp_path: Path) -> None:
    page = (ROOT / "docs" / "src" / "python.md").read_text()
    blocks = python_blocks(page)
    assert len(blocks) >= 2
    run_blocks(blocks, tmp_path)
    # the sweep that writes a directory wrote one, as `gaitopt sweep --out`
    out = tmp_path / "out" / "vmap"
    for name in ("points.csv", "points.parquet", "sweep.json", "journal.jsonl"):
        assert (out / name).is_file(), name
    assert list((out / "gaits").glob("*.json")) and (out / "plots").is_dir()


def test_the_package_doctest() -> None:
    failed, tried = doctest.testmod(gaitopt, verbose=False)
    assert tried > 0 and failed == 0
