"""examples/notebook.ipynb executes (a walk, a run, a 3 x 3 map) in a
kernel of this interpreter, and shows the viewer inline."""

from __future__ import annotations

import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from conftest import ROOT


def test_the_notebook_executes(tmp_path: Path) -> None:
    nb = nbformat.read(ROOT / "examples" / "notebook.ipynb", as_version=4)
    client = NotebookClient(
        nb,
        timeout=600,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    t0 = time.monotonic()
    client.execute()
    print(f"\nnotebook executed in {time.monotonic() - t0:.1f} s")
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any(h.startswith("<iframe srcdoc=") for h in html), "the inline viewer"
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    # the walk and the run are what they say, the walk solved exactly
    assert "<Gait walk (s1 d s2 d) V=0.4 D=1.2" in text and "cost: exact" in text, text
    assert "<Gait run (s1 f s2 f) V=1.2 D=2.8" in text, text
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3, "the walk's, the run's and the map's figures"
