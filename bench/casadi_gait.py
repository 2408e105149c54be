#!/usr/bin/env python3
"""CasADi + Ipopt (MUMPS) re-implementation of gaitopt's gait NLP.

Usage: python bench/casadi_gait.py PROBLEM.json [--repeat R] [--check-only]

PROBLEM.json is written by `gaitopt bench` (see `export()` in
crates/cli/src/bench.rs). The script rebuilds exactly the transcription of
crates/gaitopt/src/transcription/nlp.rs (same variables, same rows in the same order, same
objective quadrature: Simpson with the midpoint at the averaged leg locals,
plus the control-smoothing term) as CasADi SX expressions, checks it against gaitopt's own
values f0 and g0 at the exported starting point x0, and solves it with Ipopt
from that same x0 with the same bounds.

Exactly one JSON object is written to stdout:
  {"status", "iterations", "wall_time_s", "objective", "positive_work",
   "f0_error", "g0_max_error"}
Everything else (logs, anything the native libraries print) goes to stderr.
"""

import argparse
import json
import math
import os
import sys
import time

# Keep stdout clean for the single JSON object: whatever the native libraries
# (CasADi, Ipopt, MUMPS) might print on file descriptor 1 is sent to stderr,
# and the result is written to a private duplicate of the original stdout.
_RESULT_FD = os.dup(1)
os.dup2(2, 1)
sys.stdout = sys.stderr

import numpy as np  # noqa: E402
import casadi as ca  # noqa: E402

TOL = 1e-9
BIG = 1e20  # gaitopt's "no bound" marker (Ipopt convention)
STATE = 4


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def emit(obj):
    with os.fdopen(_RESULT_FD, "w") as f:
        f.write(json.dumps(obj) + "\n")


def to_inf(v):
    v = np.asarray(v, dtype=float)
    v = np.where(v <= -BIG, -np.inf, v)
    return np.where(v >= BIG, np.inf, v)


def cost_rate(prob, fm, vm):
    """R(F_m, v_m): smoothed b1 [P]+ + b2 [P]-, as CostModel::rate."""
    b1, b2, eps = prob["b1"], prob["b2"], prob["smoothing"]
    p = fm * vm
    r = ca.sqrt(p * p + eps * eps)
    return (p + r) * (0.5 * b1) + (r - p) * (0.5 * b2)


def col(X, idx):
    """Column vector of X at the integer indices idx."""
    return X[[int(i) for i in idx]]


def build(prob, X):
    """Objective f, constraints g (gaitopt's row order) and unsmoothed W+."""
    phases = prob["phases"]
    foot = prob["foot"]
    P = len(phases)

    f_terms = []
    wp_terms = []
    g_rows = []

    def node_base(ph, k):
        return ph["first_node"] + k * (STATE + len(ph["contacts"]))

    def start_state(ph):
        b = node_base(ph, 0)
        return [X[b + i] for i in range(STATE)]

    def end_state(ph):
        if ph["kind"] != "f":
            b = node_base(ph, ph["intervals"])
            return [X[b + i] for i in range(STATE)]
        b = node_base(ph, 0)
        t = X[ph["duration"]]
        return [
            X[b] + X[b + 2] * t,
            X[b + 1] + X[b + 3] * t - 0.5 * t * t,
            X[b + 2],
            X[b + 3] - t,
        ]

    for p, ph in enumerate(phases):
        contacts = ph["contacts"]
        nc = len(contacts)
        tau = X[ph["duration"]]
        if ph["kind"] != "f":
            n = ph["intervals"]
            stride = STATE + nc
            base = ph["first_node"] + stride * np.arange(n + 1)
            xs, ys = col(X, base), col(X, base + 1)
            vxs, vys = col(X, base + 2), col(X, base + 3)
            ia, ib = list(range(n)), list(range(1, n + 1))

            # per-(node, contact) leg terms
            dxs, fs, ldots, axs, ays = [], [], [], [], []
            for c, ct in enumerate(contacts):
                xc = X[foot[ct["leg"]]] + ct["foot_shift"]
                dx = xs - xc
                fc = col(X, base + STATE + c)
                l = ca.sqrt(dx * dx + ys * ys)
                ldot = (dx * vxs + ys * vys) / l
                dxs.append(dx)
                fs.append(fc)
                ldots.append(ldot)  # telescoping leg: F_m = F, v_m = l̇
                axs.append(fc * dx / l)
                ays.append(fc * ys / l)

            # 1a. defects, 4 per interval: x, y, vx, vy
            h2 = tau * (0.5 / n)
            ax = sum(axs[1:], axs[0])
            ay = sum(ays[1:], ays[0]) - 1.0  # gravity
            d_x = xs[ib] - xs[ia] - h2 * (vxs[ia] + vxs[ib])
            d_y = ys[ib] - ys[ia] - h2 * (vys[ia] + vys[ib])
            d_vx = vxs[ib] - vxs[ia] - h2 * (ax[ia] + ax[ib])
            d_vy = vys[ib] - vys[ia] - h2 * (ay[ia] + ay[ib])
            g_rows.append(ca.reshape(ca.horzcat(d_x, d_y, d_vx, d_vy).T, 4 * n, 1))

            # 1b. node leg lengths, k-major then contact
            node_len = ca.horzcat(*[dx * dx + ys * ys for dx in dxs])
            g_rows.append(ca.reshape(node_len.T, nc * (n + 1), 1))

            # 1c. mid-interval leg lengths (Hermite cubic position), k-major
            h8 = tau / (8.0 * n)
            xm = 0.5 * (xs[ia] + xs[ib]) + h8 * (vxs[ia] - vxs[ib])
            ym = 0.5 * (ys[ia] + ys[ib]) + h8 * (vys[ia] - vys[ib])
            mids = []
            for ct in contacts:
                dxm = xm - (X[foot[ct["leg"]]] + ct["foot_shift"])
                mids.append(dxm * dxm + ym * ym)
            g_rows.append(ca.reshape(ca.horzcat(*mids).T, nc * n, 1))

            # objective and W+: Simpson in time, at the nodes and at interval
            # midpoints, where the node function is evaluated at the averaged
            # leg locals z̄ = ((dx_k+dx_{k+1})/2, ȳ, v̄x, v̄y, F̄) (mid_locals)
            h = tau / n
            w = np.full(n + 1, 1.0 / 3.0)
            w[0] = w[-1] = 1.0 / 6.0
            ym, vxm, vym = 0.5 * (ys[ia] + ys[ib]), 0.5 * (vxs[ia] + vxs[ib]), 0.5 * (vys[ia] + vys[ib])
            for c in range(nc):
                fm, vm = fs[c], ldots[c]  # telescoping leg: F_m = F, v_m = l̇
                dxm = 0.5 * (dxs[c][ia] + dxs[c][ib])
                fbar = 0.5 * (fm[ia] + fm[ib])
                vbar = (dxm * vxm + ym * vym) / ca.sqrt(dxm * dxm + ym * ym)  # l̇(z̄)
                f_terms.append(h * ca.dot(ca.DM(w), cost_rate(prob, fm, vm)))
                f_terms.append((2.0 / 3.0) * h * ca.sum1(cost_rate(prob, fbar, vbar)))
                wp_terms.append(h * ca.dot(ca.DM(w), ca.fmax(fm * vm, 0)))
                wp_terms.append((2.0 / 3.0) * h * ca.sum1(ca.fmax(fbar * vbar, 0)))

        # 2. state continuity into the next phase (cyclic)
        q = (p + 1) % P
        nxt = phases[q]
        s, e = start_state(nxt), end_state(ph)
        g_rows.append(ca.vertcat(*[s[i] - e[i] for i in range(STATE)]))

        # 3. force continuity for legs in contact in both p and q
        fc_rows = []
        legs_q = [ct["leg"] for ct in nxt["contacts"]]
        for c, ct in enumerate(contacts):
            if ct["leg"] in legs_q:
                cq = legs_q.index(ct["leg"])
                fq = node_base(nxt, 0) + STATE + cq
                fp = node_base(ph, ph["intervals"]) + STATE + c
                fc_rows.append(X[fq] - X[fp])
        if fc_rows:
            g_rows.append(ca.vertcat(*fc_rows))

    # Σ τ = T
    g_rows.append(sum([X[ph["duration"]] for ph in phases[1:]], X[phases[0]["duration"]]))

    # control smoothing ρ Σ_legs Σ_i (u_{i+1} − 2u_i + u_{i−1})² (regularization)
    rho = float(prob["force_regularization"])
    if rho != 0.0:
        for chain in prob["control_chains"]:
            if len(chain) >= 3:
                u = col(X, chain)
                d2 = u[2:] - 2.0 * u[1:-1] + u[:-2]
                f_terms.append(rho * ca.sumsqr(d2))

    f = sum(f_terms[1:], f_terms[0]) if f_terms else ca.SX(0)
    wp = sum(wp_terms[1:], wp_terms[0]) if wp_terms else ca.SX(0)
    return f, ca.vertcat(*g_rows), wp


STATUS = {"Solve_Succeeded": "converged", "Solved_To_Acceptable_Level": "acceptable"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("problem")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--check-only", action="store_true")
    args = ap.parse_args()
    if args.repeat < 1:
        log("error: --repeat must be at least 1")
        return 2

    with open(args.problem) as fh:
        prob = json.load(fh)
    missing = [k for k in ("force_regularization", "control_chains") if k not in prob]
    if missing:
        log(f"error: {args.problem} lacks {', '.join(missing)}; "
            f"it was written by an older gaitopt, export it again")
        return 2
    n, m = int(prob["n"]), int(prob["m"])
    x0 = np.asarray(prob["x0"], dtype=float)

    t0 = time.perf_counter()
    X = ca.SX.sym("x", n)
    f, g, wp = build(prob, X)
    if g.shape != (m, 1):
        log(f"error: the CasADi transcription has {g.shape[0]} rows, gaitopt has {m}")
        return 3
    fgw = ca.Function("fgw", [X], [f, g, wp])
    t_graph = time.perf_counter() - t0

    # exactness check at x0 against gaitopt's own values
    f_x0, g_x0, wp_x0 = (np.asarray(v).ravel() for v in fgw(x0))
    f0_error = abs(float(f_x0[0]) - float(prob["f0"]))
    gdiff = np.abs(g_x0 - np.asarray(prob["g0"], dtype=float))
    g0_max_error = float(gdiff.max()) if m else 0.0
    log(f"{os.path.basename(args.problem)}: n={n} m={m}, graph {t_graph:.3f} s, "
        f"|f(x0)-f0|={f0_error:.3e}, max|g(x0)-g0|={g0_max_error:.3e}")
    if not (f0_error <= TOL and g0_max_error <= TOL):
        bad = int(np.argmax(gdiff)) if m else -1
        log(f"error: the CasADi transcription differs from gaitopt's at x0 "
            f"(|f-f0|={f0_error:.3e}, max|g-g0|={g0_max_error:.3e} at row {bad}, "
            f"tolerance {TOL:g}); the comparison would be meaningless")
        return 4

    if args.check_only:
        emit({
            "status": "not_solved",
            "iterations": 0,
            "wall_time_s": 0.0,
            "objective": float(f_x0[0]),
            "positive_work": float(wp_x0[0]),
            "f0_error": f0_error,
            "g0_max_error": g0_max_error,
        })
        return 0

    # Ipopt defaults (tol 1e-8, monotone mu, MUMPS, exact Hessian); output off.
    opts = {
        "print_time": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",  # suppress the banner only
    }
    t0 = time.perf_counter()
    solver = ca.nlpsol("S", "ipopt", {"x": X, "f": f, "g": g}, opts)
    t_build = time.perf_counter() - t0
    log(f"nlpsol construction {t_build:.3f} s (not timed)")

    lbx, ubx = to_inf(prob["x_l"]), to_inf(prob["x_u"])
    lbg, ubg = to_inf(prob["g_l"]), to_inf(prob["g_u"])

    best = math.inf
    sol = stats = None
    for r in range(args.repeat):
        t0 = time.perf_counter()
        s = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        t = time.perf_counter() - t0
        st = solver.stats()
        log(f"run {r}: {st['return_status']}, {st['iter_count']} iterations, {t:.4f} s")
        if t < best:
            best = t
        sol, stats = s, st  # identical runs; keep the last

    xs = np.asarray(sol["x"]).ravel()
    _, _, wp_sol = fgw(xs)
    status = STATUS.get(stats["return_status"], stats["return_status"])
    emit({
        "status": status,
        "iterations": int(stats["iter_count"]),
        "wall_time_s": best,
        "objective": float(sol["f"]),
        "positive_work": float(wp_sol),
        "f0_error": f0_error,
        "g0_max_error": g0_max_error,
    })
    return 0


if __name__ == "__main__":
    sys.exit(main())
