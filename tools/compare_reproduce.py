#!/usr/bin/env python3
"""Compare two `gaitopt reproduce --out DIR` result directories case by case.

    tools/compare_reproduce.py OLD_DIR NEW_DIR

For every `<case>.json` present in both: the winning structure must be the
same and the smoothed objective and the exact metabolic cost within 0.1 %
(the cost also passes when both are below 1e-5 apart: work-free springy
gaits have costs of order 1e-4, where 0.1 % is below the solver tolerance).
It also prints each case's search wall time, old and new, the starts that
ended at the iteration limit, and the starts that took more than 5x the
winner's time. A case whose new objective is lower by more than 0.1 %, with an
exact cost no higher, is reported `BETTER` (a better optimum found, e.g. another structure), not as
a difference. Exit code 1 when any case differs otherwise, 2 on bad input.
"""

import json
import sys
from pathlib import Path

REL_TOL = 1e-3
ABS_COST_TOL = 1e-5


def load(path):
    with open(path) as f:
        return json.load(f)


def winner_time(doc):
    """Wall time of the fastest start that reached the reported optimum
    (its structure, objective within 0.1 %): starts tie to rounding, so the
    one with the lowest objective is not a meaningful "winner"."""
    starts = doc.get("starts", [])
    obj = doc.get("objective")
    best = [s for s in starts if s.get("structure") == doc.get("structure")
            and s.get("status") in ("converged", "acceptable")
            and obj is not None and rel(obj, s.get("objective", float("inf"))) <= REL_TOL]
    if not best:
        return None
    return min(s.get("wall_time_s", float("inf")) for s in best)


def tail(doc):
    """(starts at the iteration limit, starts slower than 5x the winner)."""
    w = winner_time(doc)
    limit, slow = [], []
    for s in doc.get("starts", []):
        tag = f"{s.get('structure')}#{s.get('start')}({s.get('guess')})"
        if s.get("status") == "iteration_limit":
            limit.append(tag)
        if w and s.get("wall_time_s", 0.0) > 5.0 * w:
            slow.append(f"{tag} {s.get('wall_time_s', 0.0):.2f}s/{s.get('iterations')}it")
    return limit, slow


def rel(a, b):
    return abs(a - b) / max(abs(a), 1e-300)


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    old_dir, new_dir = Path(sys.argv[1]), Path(sys.argv[2])
    for d in (old_dir, new_dir):
        if not d.is_dir():
            print(f"error: {d} is not a directory", file=sys.stderr)
            sys.exit(2)
    names = sorted(p.name for p in old_dir.glob("*.json") if (new_dir / p.name).exists())
    if not names:
        print("error: no case JSON in both directories", file=sys.stderr)
        sys.exit(2)
    bad = 0
    n_better = 0
    t_old = t_new = 0.0
    print(f"{'case':34} {'structure':12} {'d obj %':>9} {'d cost %':>9} {'old s':>7} {'new s':>7}  verdict")
    for n in names:
        o, w = load(old_dir / n), load(new_dir / n)
        case = n[:-5]
        if o.get("status") == "failed" or w.get("status") == "failed":
            same = o.get("status") == w.get("status")
            print(f"{case:34} failed: old {o.get('status')} new {w.get('status')}")
            bad += 0 if same else 1
            continue
        so, sn = o.get("structure"), w.get("structure")
        do = rel(o["objective"], w["objective"])
        dc = rel(o["cost"], w["cost"])
        ok = so == sn and do <= REL_TOL and (dc <= REL_TOL or abs(o["cost"] - w["cost"]) < ABS_COST_TOL)
        to, tn = o.get("total_wall_time_s", 0.0), w.get("total_wall_time_s", 0.0)
        t_old += to
        t_new += tn
        # better: a lower objective and no higher exact cost (a bug that
        # dropped a constraint would lower the objective, not be better)
        better = (not ok
                  and w["objective"] < o["objective"] - REL_TOL * abs(o["objective"])
                  and w["cost"] <= o["cost"] + REL_TOL * abs(o["cost"]))
        if ok:
            verdict = "ok"
        elif better:
            verdict = f"BETTER ({so} -> {sn})"
            n_better += 1
        else:
            verdict = f"DIFFERS ({so} -> {sn})"
            bad += 1
        print(f"{case:34} {str(sn):12} {100 * do:9.4f} {100 * dc:9.4f} {to:7.2f} {tn:7.2f}  {verdict}")
        for label, doc in (("old", o), ("new", w)):
            limit, slow = tail(doc)
            if limit:
                print(f"    {label} at iteration limit: {', '.join(limit)}")
            if slow:
                print(f"    {label} >5x winner: {', '.join(slow)}")
    print(f"sum of search wall times: old {t_old:.2f} s, new {t_new:.2f} s")
    print(f"{len(names)} cases, {bad} differ, {n_better} better")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
