#!/usr/bin/env python3
"""What can be checked of the minimum supported Rust version without that Rust.

    tools/check_msrv.py [--strict]

The test machines have one toolchain and cannot download another, so no
build with the declared MSRV is possible here (`cargo +1.85 …` cannot run,
nor can `cargo msrv`, which downloads toolchains). What this checks, from
`cargo metadata` (the resolved graph for this host, from Cargo.lock):

1. Every workspace crate declares a `rust-version`, and all declare the same
   one (they inherit `workspace.package.rust-version`).
2. The *effective* MSRV: the highest `rust-version` declared by any package
   in the build graph (dependencies and vendored crates included). Cargo
   refuses to build a package with a toolchain older than its
   `rust-version`, so gaitopt cannot build with anything older than that.
3. The installed `rustc` is at least the effective MSRV.
4. README.md's stated requirement ("Rust ≥ X") is at least the effective
   MSRV, so that the front door does not promise an older Rust than the
   dependencies accept.

If the declared `rust-version` is lower than the effective MSRV, the
declaration is not attainable: that is reported as a warning, and as an
error with --strict.

Not checked (it needs the old toolchain): that gaitopt's own code uses no
language or library feature newer than the declared or effective MSRV, and
that every dependency really builds with the version it declares.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def ver(s: str) -> tuple[int, int, int]:
    parts = [int(x) for x in re.findall(r"\d+", s)[:3]]
    return tuple(parts + [0] * (3 - len(parts)))  # type: ignore[return-value]


def show(v: tuple[int, int, int]) -> str:
    return f"{v[0]}.{v[1]}" + (f".{v[2]}" if v[2] else "")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--strict", action="store_true",
                    help="fail when the declared rust-version is below what the dependencies need")
    args = ap.parse_args()

    vv = subprocess.run(["rustc", "-vV"], capture_output=True, text=True, check=True).stdout
    host = re.search(r"^host: (\S+)", vv, re.M).group(1)
    rustc = ver(re.search(r"^release: (\S+)", vv, re.M).group(1))
    meta = json.loads(subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--locked", "--filter-platform", host],
        cwd=ROOT, capture_output=True, text=True, check=True).stdout)

    pkgs = {p["id"]: p for p in meta["packages"]}
    in_graph = {n["id"] for n in meta["resolve"]["nodes"]}
    members = [pkgs[i] for i in meta["workspace_members"]]
    errors: list[str] = []
    warnings: list[str] = []

    declared = {p["name"]: p.get("rust_version") for p in members}
    missing = sorted(n for n, v in declared.items() if not v)
    if missing:
        errors.append(f"workspace crates without rust-version: {', '.join(missing)}")
    values = {v for v in declared.values() if v}
    if len(values) > 1:
        errors.append(f"workspace crates declare different rust-versions: {declared}")
    decl = max((ver(v) for v in values), default=(0, 0, 0))
    print(f"declared rust-version of the {len(members)} workspace crates: {show(decl)}")

    deps = [(ver(p["rust_version"]), p["name"], p["version"]) for i, p in pkgs.items()
            if i in in_graph and i not in meta["workspace_members"] and p.get("rust_version")]
    eff = max([decl] + [d[0] for d in deps])
    above = sorted((d for d in deps if d[0] > decl), reverse=True)
    print(f"effective MSRV (highest rust-version in the build graph of {len(in_graph)} packages): {show(eff)}")
    if above:
        names = ", ".join(f"{n} {v} ({show(r)})" for r, n, v in above[:12])
        more = f" and {len(above) - 12} more" if len(above) > 12 else ""
        msg = (f"the declared rust-version {show(decl)} is not attainable: {len(above)} packages need more: "
               f"{names}{more}; raise workspace.package.rust-version to {show(eff)}")
        (errors if args.strict else warnings).append(msg)
    if rustc < eff:
        errors.append(f"the installed rustc {show(rustc)} is older than the effective MSRV {show(eff)}")
    print(f"installed rustc: {show(rustc)}")

    m = re.search(r"Rust\s*(?:≥|>=)\s*(\d+\.\d+(?:\.\d+)?)", (ROOT / "README.md").read_text())
    if not m:
        errors.append("README.md states no Rust requirement (`Rust ≥ X`)")
    else:
        stated = ver(m.group(1))
        print(f"README.md states: Rust ≥ {show(stated)}")
        if stated < eff:
            errors.append(f"README.md says Rust ≥ {show(stated)}, but the dependencies need {show(eff)}")

    print("not checked (needs that toolchain, which cannot be installed here): "
          "that the code builds with the declared or effective MSRV")
    for w in warnings:
        print(f"warning: {w}")
    for e in errors:
        print(f"error: {e}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
