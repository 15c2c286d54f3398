#!/usr/bin/python3
"""Laboratory rockfall metrics (DESIGN.md §3.4 and §4, issue #7 item 4) from the final state of runs.

Usage:
    /usr/bin/python3 validation/lab_rockfall/metrics.py OUT_DIR RUN_DIR [RUN_DIR ...]

Each RUN_DIR is a `riverblock run` output folder; the script reads its state.h5 (docs/outputs.md,
"HDF5 state layout": /blocks/points_m, /blocks/point/displacement_m, /blocks/connectivity,
/blocks/cell/block_id, /blocks/cell/material_id and the root attributes case_yaml, time_s, step),
and, if present, history.csv (v̄ at the end) and riverblock.log (wall time). Definitions
(docs/validation.md, "Laboratory rockfall"):

* vertical = -g/|g| (the case's gravity), horizontal = the plane normal to it;
* block centre c_b = Σ_e V_e x̄_e / Σ_e V_e over the block's hexahedra (x̄_e the mean of the 8 nodes,
  V_e the element volume), initial centre C_b from the reference positions X = x - displacement;
  block mass m_b = Σ_e rho_e V_e(X);
* gravity centre G = Σ m_b c_b / Σ m_b, initially G0 (from C_b), at the end G1 (from c_b);
* run-out of the gravity centre  L_cg = |horizontal part of (G1 - G0)|;
  drop                           H_cg = vertical part of (G0 - G1);
  equivalent friction coefficient mu_eq = H_cg / L_cg;
* run-out of a cube  r_b = |horizontal part of (c_b - C_b)|, its travel;
* face groups, from the initial assembly in the frame of the chute's slope (the slope of the first
  `chute` terrain: downslope unit vector d = (cos θ, 0, -sin θ), outward normal n = (sin θ, 0, cos θ)):
  a cube of side a_b = (V_b)^(1/3) is on the front face if d·C_b >= max(d·C) - a_b/2, on the rear
  face if d·C_b <= min(d·C) + a_b/2, on the top face if n·C_b >= max(n·C) - a_b/2, on the bottom
  face if n·C_b <= min(n·C) + a_b/2 (edge and corner cubes belong to several faces); the table
  gives the mean r_b over each group;
* x_break_b = d_h·(c_b - B): where the cube ended, measured horizontally downslope (d_h = horizontal
  part of d, normalised) from the slope break B (the chute's origin + translate); < 0: on the slope.
* off_chute: cubes whose final centre is not inside the chute's outline (plan view) within 0.5 m of its
  surface (they left the chute sideways or over its end, or were thrown up); they are counted and kept
  in every mean; the gravity-centre metrics are also given for the cubes on the chute alone.
* lost: the cubes off the chute that are not on the ground around the run-out either (the chute's
  `ground_margin`, within 0.5 m of z = 0) nor on the hillside beside the slope (`hillside`, within
  0.5 m of the slope's plane): they fell out of the model. With lost = 0 the
  whole-assembly metrics are results; with lost > 0 only the on-chute ones are.

Writes OUT_DIR/<case>_positions.csv (one row per cube), OUT_DIR/summary.csv, OUT_DIR/summary.md and,
when matplotlib is available and there are runs, OUT_DIR/lab_rockfall.png.
"""
import csv
import math
import os
import re
import sys

import h5py
import numpy as np
import yaml

# The 6 tetrahedra of a hexahedron (VTK node order: 0-3 bottom, 4-7 top) around its 0-6 diagonal;
# their volumes sum to the hexahedron's exactly when its faces are planar.
_TETS = ((0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6))


def hex_volumes(xyz, conn):
    """Volume [m^3] of every hexahedron (conn [cells][8] into xyz [points][3])."""
    v = np.zeros(len(conn))
    for a, b, c, d in _TETS:
        pa, pb, pc, pd = (xyz[conn[:, i]] for i in (a, b, c, d))
        v += np.einsum("ij,ij->i", pb - pa, np.cross(pc - pa, pd - pa)) / 6.0
    return np.abs(v)


def read_state(path):
    """Block centres and masses of a state.h5: dict with ids, X0 [b][3], X1 [b][3], mass_kg, side_m."""
    with h5py.File(path, "r") as f:
        x = np.asarray(f["/blocks/points_m"], dtype=float)
        u = np.asarray(f["/blocks/point/displacement_m"], dtype=float)
        conn = np.asarray(f["/blocks/connectivity"], dtype=np.int64)
        bid = np.asarray(f["/blocks/cell/block_id"]).reshape(-1).astype(np.int64)
        mat = np.asarray(f["/blocks/cell/material_id"]).reshape(-1).astype(np.int64)
        attrs = {k: f.attrs[k] for k in f.attrs}
        vel = np.asarray(f["/blocks/point/velocity_m_s"], dtype=float) if "/blocks/point/velocity_m_s" in f else np.zeros_like(x)
    case_yaml = attrs["case_yaml"]
    if isinstance(case_yaml, bytes):
        case_yaml = case_yaml.decode()
    case = yaml.safe_load(case_yaml)
    rho = np.array([float(m["rho"]) for m in case["lagrange"]["materials"]])
    X = x - u
    vol0 = hex_volumes(X, conn)
    vol1 = hex_volumes(x, conn)
    ids = np.unique(bid)
    out = {"ids": ids, "X0": np.zeros((len(ids), 3)), "X1": np.zeros((len(ids), 3)), "mass_kg": np.zeros(len(ids)),
           "side_m": np.zeros(len(ids)), "case": case, "t_s": float(attrs.get("time_s", math.nan)),
           "step": int(attrs.get("step", 0)), "v_max_m_s": np.zeros(len(ids))}
    speed = np.linalg.norm(vel, axis=1)
    for j, b in enumerate(ids):
        e = np.nonzero(bid == b)[0]
        c0 = X[conn[e]].mean(axis=1)  # element centres [e][3]
        c1 = x[conn[e]].mean(axis=1)
        out["X0"][j] = (vol0[e, None] * c0).sum(axis=0) / vol0[e].sum()
        out["X1"][j] = (vol1[e, None] * c1).sum(axis=0) / vol1[e].sum()
        out["mass_kg"][j] = (rho[mat[e]] * vol0[e]).sum()
        out["side_m"][j] = vol0[e].sum() ** (1.0 / 3.0)
        out["v_max_m_s"][j] = speed[conn[e]].max()
    return out


def chute_frame(case):
    """Downslope unit d, slope normal n, slope break B and the chute's parameters (first chute terrain)."""
    for t in case.get("terrain") or []:
        if t.get("type") == "chute":
            th = math.radians(float(t.get("angle_deg", 35.0)))
            origin = np.array(t.get("origin", [0, 0, 0]), dtype=float) + np.array(t.get("translate", [0, 0, 0]), dtype=float)
            geo = {"theta": th, "L": float(t.get("slope_length", 4.0)), "Lr": float(t.get("runout_length", 10.0)),
                   "w0": float(t.get("width_slope", 2.0)), "w1": float(t.get("width_runout_end", 6.0)),
                   "ground": float(t.get("ground_margin", 0.0)), "hillside": bool(t.get("hillside", False))}
            return np.array([math.cos(th), 0.0, -math.sin(th)]), np.array([math.sin(th), 0.0, math.cos(th)]), origin, geo
    raise SystemExit("metrics.py: the case has no terrain of type chute (needed for the slope frame)")


def on_slope_plane(u, y, z, geo, half_width, tol_m):
    """True where a point (relative to the slope break) lies over the slope's length, within
    |y| <= half_width, within tol_m of the slope's plane."""
    th = geo["theta"]
    return ((u >= -geo["L"] * math.cos(th)) & (u <= 0) & (np.abs(y) <= half_width) &
            (np.abs(z + u * math.tan(th)) < tol_m))


def on_chute(P, B, geo, tol_m=0.5):
    """True where a point lies inside the chute's outline (plan view) within tol_m of its surface."""
    u, y, z = P[:, 0] - B[0], P[:, 1] - B[1], P[:, 2] - B[2]
    Lr, w0, w1 = geo["Lr"], geo["w0"], geo["w1"]
    on_slope = on_slope_plane(u, y, z, geo, w0 / 2, tol_m)
    w = w0 + (w1 - w0) * np.clip(u / Lr, 0, 1) if Lr > 0 else np.full_like(u, w0)
    on_runout = (u > 0) & (u <= Lr) & (np.abs(y) <= w / 2) & (np.abs(z) < tol_m)
    return on_slope | on_runout


def on_ground(P, B, geo, tol_m=0.5):
    """True where a point lies on the ground around the run-out (ground_margin > 0) or on the hillside
    beside the slope (hillside: true), within tol_m of it."""
    g = geo["ground"]
    if not g > 0:
        return np.zeros(len(P), dtype=bool)
    u, y, z = P[:, 0] - B[0], P[:, 1] - B[1], P[:, 2] - B[2]
    W = max(geo["w0"], geo["w1"]) / 2 + g  # the ground's half width, as the terrain generator makes it
    ground = (u >= 0) & (u <= geo["Lr"] + g) & (np.abs(y) <= W) & (np.abs(z) < tol_m)
    if geo.get("hillside"):  # the slope's plane beside the slope out to |y| = W (terrain generator)
        ground |= on_slope_plane(u, y, z, geo, W, tol_m)
    return ground


def metrics(state):
    """All metrics of one run's state (dict from read_state)."""
    case = state["case"]
    g = np.array(case.get("gravity", [0, 0, -9.81]), dtype=float)
    up = -g / np.linalg.norm(g)
    d, n, B, geo = chute_frame(case)
    X0, X1, m, a = state["X0"], state["X1"], state["mass_kg"], state["side_m"]
    horiz = lambda v: v - np.outer(v @ up, up) if v.ndim == 2 else v - (v @ up) * up
    G0 = (m[:, None] * X0).sum(axis=0) / m.sum()
    G1 = (m[:, None] * X1).sum(axis=0) / m.sum()
    L_cg = float(np.linalg.norm(horiz(G1 - G0)))
    H_cg = float((G0 - G1) @ up)
    travel = np.linalg.norm(horiz(X1 - X0), axis=1)
    dh = horiz(d)
    dh /= np.linalg.norm(dh)
    x_break = (X1 - B) @ dh
    sd, sn = X0 @ d, X0 @ n
    groups = {
        "front": sd >= sd.max() - 0.5 * a,
        "rear": sd <= sd.min() + 0.5 * a,
        "top": sn >= sn.max() - 0.5 * a,
        "bottom": sn <= sn.min() + 0.5 * a,
    }
    off = ~on_chute(X1, B, geo)
    on = ~off
    lost = off & ~on_ground(X1, B, geo)
    if on.any():  # the same metrics for the cubes that stayed on the chute (initial and final of that subset)
        G0on = (m[on, None] * X0[on]).sum(axis=0) / m[on].sum()
        G1on = (m[on, None] * X1[on]).sum(axis=0) / m[on].sum()
        L_on, H_on = float(np.linalg.norm(horiz(G1on - G0on))), float((G0on - G1on) @ up)
    else:
        L_on = H_on = math.nan
    r = {"case": case["case"]["name"], "cubes": len(m), "mass_kg": float(m.sum()),
         "E_Pa": float(case["lagrange"]["materials"][0]["E"]), "t_end_s": state["t_s"], "steps": state["step"],
         "G0": G0, "G1": G1, "L_cg_m": L_cg, "H_cg_m": H_cg, "mu_eq": H_cg / L_cg if L_cg > 0 else math.nan,
         "travel_mean_m": float(travel.mean()), "x_break_G1_m": float((G1 - B) @ dh),
         "x_break_max_m": float(x_break.max()), "off_chute": int(off.sum()), "lost": int(lost.sum()),
         "v_node_max_end_m_s": float(state["v_max_m_s"].max()),
         "v_max_on_chute_end_m_s": float(state["v_max_m_s"][on].max()) if on.any() else math.nan,
         "L_cg_on_chute_m": L_on, "H_cg_on_chute_m": H_on,
         "mu_eq_on_chute": H_on / L_on if L_on > 0 else math.nan, "travel": travel, "off": off, "lost_mask": lost, "x_break": x_break, "groups": groups}
    for k, sel in groups.items():
        r[f"runout_{k}_m"] = float(travel[sel].mean())
        r[f"n_{k}"] = int(sel.sum())
    return r


def run_facts(run_dir):
    """v̄ at the end (history.csv) and the wall time (riverblock.log) of a run, NaN if absent."""
    facts = {"v_bar_end_m_s": math.nan, "v_bar_max_m_s": math.nan, "wall_s": math.nan, "energy_error_rel_end": math.nan,
             "energy_error_max_J": math.nan, "t_ledger_1pct_s": math.nan}
    h = os.path.join(run_dir, "history.csv")
    if os.path.exists(h):
        with open(h) as f:
            rows = list(csv.DictReader(f))
        if rows:
            vb = [float(r["v_bar_blocks_m_s"]) for r in rows if r.get("v_bar_blocks_m_s") not in (None, "", "nan")]
            if vb:
                facts["v_bar_end_m_s"], facts["v_bar_max_m_s"] = vb[-1], max(vb)
            if rows[-1].get("energy_error_rel"):
                facts["energy_error_rel_end"] = float(rows[-1]["energy_error_rel"])
            err = [abs(float(r["energy_error_J"])) for r in rows if r.get("energy_error_J")]
            if err:
                facts["energy_error_max_J"] = max(err)
            # first row where the balance error exceeds 1 % of the potential energy released so far
            for r in rows:
                if r.get("energy_error_J") and r.get("Ep_blocks_J"):
                    e, ep = abs(float(r["energy_error_J"])), abs(float(r["Ep_blocks_J"]))
                    if ep > 0 and e > 0.01 * ep:
                        facts["t_ledger_1pct_s"] = float(r["t_s"])
                        break
    log = os.path.join(run_dir, "riverblock.log")
    if os.path.exists(log):
        with open(log) as f:
            for line in f:
                mt = re.search(r"stopped: .* after (\d+) steps at t = \S+ s \(([0-9.]+) s wall\)", line)
                if mt:
                    facts["wall_s"] = float(mt.group(2))
    return facts


COLUMNS = [  # (key, header, format)
    ("case", "case", "{}"), ("cubes", "cubes", "{}"), ("E_Pa", "E [Pa]", "{:.3g}"), ("t_end_s", "t_end [s]", "{:.3f}"),
    ("v_bar_end_m_s", "v̄ end [m/s]", "{:.2e}"), ("v_node_max_end_m_s", "max node speed end [m/s]", "{:.2e}"),
    ("L_cg_m", "L_cg [m]", "{:.4f}"), ("H_cg_m", "H_cg [m]", "{:.4f}"), ("mu_eq", "mu_eq = H/L", "{:.4f}"),
    ("x_break_G1_m", "G1 beyond break [m]", "{:.4f}"), ("x_break_max_m", "farthest cube beyond break [m]", "{:.4f}"),
    ("travel_mean_m", "mean cube run-out [m]", "{:.4f}"),
    ("runout_front_m", "front [m]", "{:.4f}"), ("runout_rear_m", "rear [m]", "{:.4f}"),
    ("runout_top_m", "top [m]", "{:.4f}"), ("runout_bottom_m", "bottom [m]", "{:.4f}"),
    ("off_chute", "off chute", "{}"), ("lost", "fell out", "{}"), ("v_max_on_chute_end_m_s", "max speed on chute end [m/s]", "{:.2e}"),
    ("L_cg_on_chute_m", "L_cg on chute [m]", "{:.4f}"), ("mu_eq_on_chute", "mu_eq on chute", "{:.4f}"),
    ("steps", "steps", "{}"), ("dt_mean_s", "mean dt [s]", "{:.3e}"),
    ("wall_s", "wall [s]", "{:.0f}"), ("energy_error_rel_end", "ledger error end", "{:.2e}"),
    ("energy_error_max_J", "max abs ledger error [J]", "{:.3g}"),
    ("t_ledger_1pct_s", "ledger error > 1 % of released Ep from t [s]", "{:.2f}"),
]


def fmt(v, f):
    if isinstance(v, float) and math.isnan(v):
        return "n/a"
    return f.format(v)


def write_positions(path, st, r):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["block_id", "mass_kg", "x0_m", "y0_m", "z0_m", "x1_m", "y1_m", "z1_m", "runout_m",
                    "x_beyond_break_m", "front", "rear", "top", "bottom"])
        for j, b in enumerate(st["ids"]):
            w.writerow([int(b), "%.17g" % st["mass_kg"][j]] + ["%.17g" % v for v in st["X0"][j]] +
                       ["%.17g" % v for v in st["X1"][j]] + ["%.17g" % r["travel"][j], "%.17g" % r["x_break"][j]] +
                       [int(r["groups"][k][j]) for k in ("front", "rear", "top", "bottom")])


def plot(out_dir, results):
    """Left: the deposits in plan view (cubes on the chute; those off it are counted in the legend).
    Right: run-outs and mu_eq against the cubes per edge; runs at the most common E joined by lines,
    the others (the stiffness check) as open markers."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = next(t for t in results[0]["_case"]["terrain"] if t.get("type") == "chute")
    th = math.radians(float(t.get("angle_deg", 35))); L = float(t.get("slope_length", 4))
    Lr = float(t.get("runout_length", 10)); w0 = float(t.get("width_slope", 2)); w1 = float(t.get("width_runout_end", 6))
    ox = float(np.add(t.get("origin", [0, 0, 0]), t.get("translate", [0, 0, 0]))[0])
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5), gridspec_kw={"width_ratios": [1.5, 1]})
    ax = axes[0]
    for r in results:
        X1, on, ground = r["_plan"], ~r["_off"], r["_off"] & ~r["_lost"]
        ax.plot(X1[on, 0], X1[on, 1], "s", ms=2.5, alpha=0.7,
                label=f"{r['case']} ({r['cubes']} cubes, {r['off_chute']} off the chute, {r['lost']} fell out)")
        col = ax.lines[-1].get_color()
        if ground.any():
            ax.plot(X1[ground, 0], X1[ground, 1], "s", ms=2.5, mfc="none", color=col)
        ax.plot(r["G1"][0], r["G1"][1], "+", ms=12, color=col)
    xs = [ox - L * math.cos(th), ox, ox + Lr, ox + Lr, ox, ox - L * math.cos(th), ox - L * math.cos(th)]
    ys = [w0 / 2, w0 / 2, w1 / 2, -w1 / 2, -w0 / 2, -w0 / 2, w0 / 2]
    ax.plot(xs, ys, "k-", lw=0.8)
    g = float(t.get("ground_margin", 0))
    if g > 0:  # the ground's outline; cubes on it are open markers
        W = max(w0, w1) / 2 + g
        x0 = ox - L * math.cos(th) if t.get("hillside") else ox  # the hillside's outline, when there is one
        ax.plot([x0, x0, ox + Lr + g, ox + Lr + g, x0, x0], [w0 / 2 if x0 == ox else W, W, W, -W, -W, -w0 / 2 if x0 == ox else -W],
                color="0.5", lw=0.8, ls=":")
    ax.axvline(ox, color="0.6", lw=0.6, ls="--")
    ax.set_xlim(ox - L * math.cos(th) - 0.3, ox + Lr + max(g, 0.3))
    ax.set_ylim(-w1 / 2 - max(g, 0.5), w1 / 2 + max(g, 0.5) + 1.0)
    ax.set_xlabel("x [m] (slope break at x = %g m; the slope rises to the left)" % ox)
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title("final cube centres on the chute (plan view); + gravity centre of all cubes")
    ax.legend(fontsize=7, loc="upper left")
    ax = axes[1]
    Es = [r["E_Pa"] for r in results]
    E_main = max(set(Es), key=Es.count)
    ax2 = ax.twinx()
    series = (("L_cg_m", "gravity centre L_cg", "o", "k"), ("runout_front_m", "front", "v", "C0"),
              ("runout_rear_m", "rear", "^", "C1"), ("runout_top_m", "top", "s", "C2"),
              ("runout_bottom_m", "bottom", "d", "C3"))
    main = [r for r in results if r["E_Pa"] == E_main]
    other = [r for r in results if r["E_Pa"] != E_main]
    edge = lambda rs: [round(r["cubes"] ** (1 / 3)) for r in rs]
    for key, lab, mk, col in series:
        ax.plot(edge(main), [r[key] for r in main], mk + "-", color=col, label=f"{lab}, E = {E_main / 1e9:g} GPa")
        if other:
            ax.plot(edge(other), [r[key] for r in other], mk, color=col, mfc="none", ms=9)
    ax2.plot(edge(main), [r["mu_eq"] for r in main], "r*:", label="mu_eq = H_cg/L_cg (all cubes)")
    ax2.plot(edge(main), [r["mu_eq_on_chute"] for r in main], "m*--", label="mu_eq, cubes on the chute")
    if other:
        ax2.plot(edge(other), [r["mu_eq_on_chute"] for r in other], "m*", mfc="none", ms=10,
                 label="open markers: " + ", ".join(sorted({f"E = {r['E_Pa'] / 1e9:g} GPa" for r in other})))
    ax2.axhline(math.tan(th), color="0.5", lw=0.6, ls=":")
    ax.set_xlabel("cubes per edge of the assembly")
    ax.set_ylabel("horizontal run-out of the cubes' centres [m]")
    ax2.set_ylabel("equivalent friction coefficient (dotted grey: tan of the slope)", color="r")
    ax.legend(fontsize=7, loc="upper left")
    ax2.legend(fontsize=7, loc="upper right")
    ax.set_title("run-out and mu_eq vs assembly size")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "lab_rockfall.png"), dpi=120)


def main(argv):
    if len(argv) < 3:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    out_dir, runs = argv[1], argv[2:]
    os.makedirs(out_dir, exist_ok=True)
    results = []
    for run in runs:
        st = read_state(os.path.join(run, "state.h5"))
        r = metrics(st)
        r.update(run_facts(run))
        r["dt_mean_s"] = r["t_end_s"] / r["steps"] if r["steps"] > 0 else math.nan
        r["_plan"], r["_case"], r["_off"], r["_lost"] = st["X1"], st["case"], r["off"], r["lost_mask"]
        write_positions(os.path.join(out_dir, f"{r['case']}_positions.csv"), st, r)
        results.append(r)
    results.sort(key=lambda r: (r["cubes"], r["case"]))
    with open(os.path.join(out_dir, "summary.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([k for k, _, _ in COLUMNS] + ["G0_x_m", "G0_y_m", "G0_z_m", "G1_x_m", "G1_y_m", "G1_z_m"])
        for r in results:
            w.writerow([r[k] if isinstance(r[k], (int, str)) else "%.17g" % r[k] for k, _, _ in COLUMNS] +
                       ["%.17g" % v for v in r["G0"]] + ["%.17g" % v for v in r["G1"]])
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("| " + " | ".join(h for _, h, _ in COLUMNS) + " |\n")
        f.write("|" + "---|" * len(COLUMNS) + "\n")
        for r in results:
            f.write("| " + " | ".join(fmt(r[k], fm) for k, _, fm in COLUMNS) + " |\n")
    for r in results:
        print(f"{r['case']}: {r['cubes']} cubes, L_cg = {r['L_cg_m']:.4f} m, H_cg = {r['H_cg_m']:.4f} m, "
              f"mu_eq = {r['mu_eq']:.4f}; run-out front/rear/top/bottom = {r['runout_front_m']:.4f} / "
              f"{r['runout_rear_m']:.4f} / {r['runout_top_m']:.4f} / {r['runout_bottom_m']:.4f} m; "
              f"v̄ at the end {fmt(r['v_bar_end_m_s'], '{:.2e}')} m/s; off the chute {r['off_chute']}")
    try:
        plot(out_dir, results)
    except ImportError as e:  # matplotlib missing: the tables are the result
        print(f"metrics.py: no plot ({e})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
