#!/usr/bin/env python3
"""Regenerate tests/data/best_known.json: every figure preset solved with
`gaitopt solve --thorough` (12 starts per structure, none pruned, the
cross-structure polish) in both formulations, the paper's smoothed one
(the preset's own smoothing) and the exact one (smoothing = 0). The file
keeps each case's best minimised cost; tests/best_known.rs checks that the
default search reaches each within 0.1 %.

Usage: tools/best_known.py [GAITOPT_BINARY]   (default target/release/gaitopt)
"""
import json
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

root = Path(__file__).resolve().parent.parent
binary = sys.argv[1] if len(sys.argv) > 1 else str(root / "target/release/gaitopt")
out = {}
for preset in sorted((root / "config/cases").glob("*.toml")):
    spec = tomllib.loads(preset.read_text())
    forms = {"preset": []}
    if spec.get("smoothing", 0) > 0:
        forms["exact"] = ["--smoothing", "0"]
    case = {}
    for name, extra in forms.items():
        with tempfile.TemporaryDirectory() as d:
            j = Path(d) / "g.json"
            subprocess.run([binary, "solve", "--config", str(preset), "--thorough", "--quiet",
                            "--json", str(j), *extra], check=True)
            g = json.loads(j.read_text())
        case[name] = {
            "cost_formulation": g["cost_formulation"],
            "cost_smoothing": g["cost_smoothing"],
            "cost": g["cost"],
            "metabolic_cost": g["metabolic_cost"],
            "gait_class": g["gait_class"],
            "structure": g["structure"],
            "starts_run": len(g["starts"]),
        }
        print(preset.stem, name, case[name]["cost"], case[name]["gait_class"], flush=True)
    out[preset.stem] = case
doc = {
    "about": "best optima of tools/best_known.py: solve --thorough per preset, "
             "the preset's formulation and, for a smoothed preset, the exact one; "
             "cost is the minimised cost per stride (m g l)",
    "cases": out,
}
path = root / "tests/data/best_known.json"
path.parent.mkdir(exist_ok=True)
path.write_text(json.dumps(doc, indent=1) + "\n")
print("wrote", path)
