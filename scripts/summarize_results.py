#!/usr/bin/env python3
"""Writes docs/RESULTS.md from the `nbv compare` directories scripts/results.sh makes.

usage: summarize_results.py [RUNS=runs/results] [--out docs/RESULTS.md] [--configs configs]
                            [--seeds 1-6] [--ablation-seeds 1-3]

The whole of docs/RESULTS.md is generated here (this script is its source of truth): the protocol
prose, the Table-1 layout per mode, the strategy tables, every run, the ablations and the
targets. Table 1's modes are the paper and default strategies of RUNS/compare (run directories
RUNS/compare/runs/<scene>/<strategy>/seed_<N>/); ablation X is the default strategy of
RUNS/ablation_X. The strategy tables are RUNS/compare/summary.md, which `nbv compare` writes, and
the verdicts under them are read from RUNS/compare/results.csv. A run still "running" is left out
and said so.
"""
import argparse
import csv
import glob
import json
import math
import os
import pathlib
import statistics as st
import sys
import time

SCENES = ["shelf_cabinet", "occluded_chair"]
SCENE_NAMES = {"shelf_cabinet": "shelf and cabinet", "occluded_chair": "occluded chair"}
# Santos et al. 2020, Table 1 (real robot, 6 runs each): exploration volume m^3, iterations, distance m.
PAPER = {
    "shelf_cabinet": {"volume": 3.531, "views": (8.00, 1.789), "distance": (8.525, 1.084)},
    "occluded_chair": {"volume": 2.140, "views": (5.17, 0.408), "distance": (6.365, 1.089)},
}
# Targets per mode and scene: mean views and mean pose distance (m) at most this.
TARGETS = {
    "paper": {"shelf_cabinet": (8.0, 8.5), "occluded_chair": (5.2, 6.4)},
    "default": {"shelf_cabinet": (6.0, 6.4), "occluded_chair": (3.9, 4.8)},
}
MAIN_MODES = ["paper", "default"]
MODE_CONFIG = {"paper": "configs/paper.yaml", "default": "configs/default.yaml"}
PROTOCOL = {"resolution_m": 0.04, "n_candidates": 150, "score_threshold": 0.001}
MIN_OBSERVABLE_KNOWN = 0.99
MIN_THRESHOLD_STOPS = 5  # of 6 runs per scene
MAX_PATH_RATIO = 1.5     # default mode: median camera_path_m / pose_distance_m
MAX_COMPUTE_S = 1.0      # sample + evaluate + plan, every iteration


# ----------------------------------------------------------------------------------- reading

def run_dir(runs_dir, mode, scene, seed):
    """Where `nbv compare` put the run: a strategy of RUNS/compare, or the default of an ablation's grid."""
    if mode.startswith("ablation_"):
        return os.path.join(runs_dir, mode, "runs", scene, "default", f"seed_{seed}")
    return os.path.join(runs_dir, "compare", "runs", scene, mode, f"seed_{seed}")


def parse_seeds(text):
    """nbv compare's seed syntax ("1-6", "1,3,5") or a space-separated list."""
    out = []
    for part in text.replace(",", " ").split():
        a, _, b = part.partition("-")
        for s in range(int(a), int(b or a) + 1):
            if s not in out:
                out.append(s)
    return out


def load_runs(runs_dir, mode, seeds):
    """{scene: [summary, ...]} of the finished runs of a mode, and the unfinished / missing ones."""
    out, unfinished, missing = {}, [], []
    for scene in SCENES:
        out[scene] = []
        for seed in seeds:
            f = os.path.join(run_dir(runs_dir, mode, scene, seed), "summary.json")
            if not os.path.exists(f):
                missing.append(f"{scene} seed {seed}")
                continue
            try:
                with open(f) as fh:
                    s = json.load(fh)
            except (OSError, json.JSONDecodeError) as e:
                unfinished.append(f"{scene} seed {seed} (unreadable: {e})")
                continue
            if s.get("status") == "running":
                unfinished.append(f"{scene} seed {seed} (still running)")
                continue
            s["_seed"] = seed
            s["_mtime"] = os.path.getmtime(f)
            out[scene].append(s)
    return out, unfinished, missing


def ablation_modes(configs_dir):
    """[(mode, config path, what it changes)] for every configs/ablations/*.yaml, by name."""
    out = []
    for f in sorted(glob.glob(os.path.join(configs_dir, "ablations", "*.yaml"))):
        what = ""
        with open(f) as fh:
            for line in fh:
                line = line.strip()
                if line.startswith("#"):
                    what = line.lstrip("#").strip()
                    break
                if line:
                    break
        name = os.path.splitext(os.path.basename(f))[0]
        out.append(("ablation_" + name, os.path.relpath(f), what or "(the file's first line is no comment)"))
    return out


# ----------------------------------------------------------------------------------- figures

def num(v):
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def vals(runs, key, scale=1.0):
    return [num(r.get(key)) * scale for r in runs if num(r.get(key)) is not None]


def mean_sd(v):
    if not v:
        return None, None
    return st.mean(v), (st.stdev(v) if len(v) > 1 else 0.0)


def fmt_ms(v, digits=2):
    m, s = mean_sd(v)
    return "–" if m is None else f"{m:.{digits}f} ± {s:.{digits}f}"


def fmt(v, digits=2, unit=""):
    return "–" if v is None else f"{v:.{digits}f}{unit}"


def ratio(r):
    p, c = num(r.get("pose_distance_m")), num(r.get("camera_path_m"))
    return c / p if p and c is not None and p > 0 else None


def compute_times(runs):
    """Seconds of sample + evaluate + plan of every iteration of the runs."""
    t = []
    for r in runs:
        for row in r.get("per_iteration") or []:
            parts = [num(row.get(k)) for k in ("sample_ms", "eval_ms", "plan_ms")]
            if all(p is not None for p in parts):
                t.append(sum(parts) / 1000.0)
    return t


def stop_reasons(runs):
    counts = {}
    for r in runs:
        k = r.get("stop_reason", "?")
        counts[k] = counts.get(k, 0) + 1
    return ", ".join(f"{k} ×{v}" for k, v in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))) or "–"


def views_to(runs, key):
    """'mean ± sd (reached in k/n)' over the runs that reached the level."""
    reached = [num(r.get(key)) for r in runs if num(r.get(key)) is not None]
    if not runs:
        return "–"
    judged = [r for r in runs if num(r.get("observable_known_fraction")) is not None]
    if not judged:
        return "no oracle"
    m = fmt_ms(reached, 1) if reached else "never"
    return f"{m} ({len(reached)}/{len(runs)})"


def run_config(r):
    c = r.get("config") or {}
    return {"resolution_m": (c.get("map") or {}).get("resolution_m", r.get("resolution_m")),
            "n_candidates": (c.get("sampling") or {}).get("n_candidates"),
            "score_threshold": (c.get("stop") or {}).get("score_threshold", r.get("threshold"))}


def protocol_note(all_runs):
    """Departures from the protocol's resolution, candidates or threshold, grouped by mode and value."""
    groups = {}
    for mode, by_scene in all_runs.items():
        for scene, runs in by_scene.items():
            for r in runs:
                c = run_config(r)
                for k, want in PROTOCOL.items():
                    if c[k] is None or abs(float(c[k]) - want) > 1e-12:
                        groups.setdefault((mode, k, c[k]), []).append(f"{scene} {r['_seed']}")
    return [f"{mode}: {k} = {v} in {len(runs)} run(s) ({', '.join(runs)})" for (mode, k, v), runs in groups.items()]


# ----------------------------------------------------------------------------------- tables

def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def table1(by_scene):
    rows = []
    for scene in SCENES:
        runs, p = by_scene[scene], PAPER[scene]
        # Table 1's volume is the declared box (the paper's figure), not the grid's exploration_volume_m3.
        vol = [math.prod(b["max"][a] - b["min"][a] for a in range(3))
               for b in (r["exploration_volume"] for r in runs if "exploration_volume" in r)]
        rows.append([SCENE_NAMES[scene], (fmt(vol[0], 3) if vol else "–") + f" (paper {p['volume']:.3f})", len(runs),
                     fmt_ms(vals(runs, "views")), fmt_ms(vals(runs, "pose_distance_m"), 3),
                     f"{p['views'][0]:.2f} ± {p['views'][1]:.3f}", f"{p['distance'][0]:.3f} ± {p['distance'][1]:.3f}"])
    return table(["scene", "exploration volume m³", "runs", "views", "pose distance m",
                  "paper iterations", "paper distance m"], rows)


def details(by_scene):
    rows = []
    for scene in SCENES:
        runs = by_scene[scene]
        okf = vals(runs, "observable_known_fraction", 100)
        t = compute_times(runs)
        ratios = [x for x in (ratio(r) for r in runs) if x is not None]
        rows.append([SCENE_NAMES[scene], fmt_ms(vals(runs, "iterations")), fmt_ms(vals(runs, "camera_path_m")),
                     fmt(st.median(ratios)) if ratios else "–", fmt(min(okf)) if okf else "–",
                     sum(int(num(r.get("collisions")) or 0) for r in runs) if runs else "–", stop_reasons(runs),
                     views_to(runs, "views_to_95"), views_to(runs, "views_to_99"),
                     fmt_ms(vals(runs, "precision", 100), 1), fmt_ms(vals(runs, "recall", 100), 1),
                     f"{st.median(t):.2f} / {max(t):.2f}" if t else "–"])
    return table(["scene", "iterations", "camera path m", "path / pose (median)", "observable known % (min)",
                  "collisions", "stop reasons", "views to 95 %", "views to 99 %", "precision %", "recall %",
                  "compute s / iteration (median / max)"], rows)


def reached(r, key):
    """A run's views_to_X: the count, 'never' (judged, not reached) or '–' (no coverage judge)."""
    if num(r.get(key)) is not None:
        return r[key]
    return "never" if num(r.get("observable_known_fraction")) is not None else "–"


def per_run(all_runs):
    rows = []
    for mode, by_scene in all_runs.items():
        for scene in SCENES:
            for r in sorted(by_scene[scene], key=lambda r: r["_seed"]):
                t = compute_times([r])
                okf = num(r.get("observable_known_fraction"))
                rows.append([mode, scene, r["_seed"], r.get("status", "?"), r.get("iterations", "–"), r.get("views", "–"),
                             r.get("stop_reason", "?"), fmt(okf * 100 if okf is not None else None),
                             fmt(num(r.get("pose_distance_m")), 3), fmt(num(r.get("camera_path_m")), 3), fmt(ratio(r)),
                             reached(r, "views_to_95"), reached(r, "views_to_99"),
                             fmt(100 * r["precision"] if num(r.get("precision")) is not None else None, 1),
                             fmt(100 * r["recall"] if num(r.get("recall")) is not None else None, 1),
                             r.get("collisions", "–"), f"{st.median(t):.2f} / {max(t):.2f}" if t else "–"])
    return table(["mode", "scene", "seed", "status", "iterations", "views", "stop reason", "observable known %",
                  "pose distance m", "camera path m", "path / pose", "views to 95 %", "views to 99 %",
                  "precision %", "recall %", "collisions", "compute s / it. (median / max)"], rows)


def ablations(all_runs, abl):
    base = all_runs.get("default", {})
    rows = []
    for mode, cfg, what in [("default", MODE_CONFIG["default"], "the default configuration (reference)")] + abl:
        by_scene = all_runs.get(mode, {})
        for scene in SCENES:
            runs = by_scene.get(scene, [])
            # Against the default's runs of the same seeds: the ablations may use fewer seeds.
            seeds = {r["_seed"] for r in runs}
            same = [r for r in base.get(scene, []) if r["_seed"] in seeds]
            bv, bp = mean_sd(vals(same, "views"))[0], mean_sd(vals(same, "pose_distance_m"))[0]
            v, p = mean_sd(vals(runs, "views"))[0], mean_sd(vals(runs, "pose_distance_m"))[0]
            dv = f"{v - bv:+.2f}" if mode != "default" and v is not None and bv is not None else ""
            dp = f"{p - bp:+.3f}" if mode != "default" and p is not None and bp is not None else ""
            okf = vals(runs, "observable_known_fraction", 100)
            rows.append([mode.replace("ablation_", ""), what, scene, len(runs), fmt_ms(vals(runs, "views")), dv,
                         fmt_ms(vals(runs, "pose_distance_m"), 3), dp, fmt_ms(vals(runs, "camera_path_m"), 3),
                         fmt(min(okf)) if okf else "–", stop_reasons(runs)])
    return table(["config", "what it changes", "scene", "runs", "views", "Δ views", "pose distance m", "Δ pose m",
                  "camera path m", "observable known % (min)", "stop reasons"], rows)


def verdict(measured, limit, unit="", lower_is_better=True, digits=2):
    """'met' / 'missed' and by how much."""
    if measured is None:
        return "not measured", "–"
    d = (limit - measured) if lower_is_better else (measured - limit)
    ok = d >= -1e-12
    rel = f" ({abs(d) / abs(limit) * 100:.0f} %)" if limit else ""
    return ("met" if ok else "missed"), f"{'by' if ok else 'missed by'} {abs(d):.{digits}f}{unit}{rel}"


def targets(all_runs, n_seeds):
    rows = []
    for mode in MAIN_MODES:
        by_scene = all_runs.get(mode, {})
        # A target over fewer runs than seeds says so in its "measured" cell.
        short = {sc: (f" [{len(by_scene.get(sc, []))} of {n_seeds} runs]" if len(by_scene.get(sc, [])) < n_seeds else "")
                 for sc in SCENES}
        first = len(rows)
        for scene in SCENES:
            runs = by_scene.get(scene, [])
            tv, tp = TARGETS[mode][scene]
            v = mean_sd(vals(runs, "views"))[0]
            p = mean_sd(vals(runs, "pose_distance_m"))[0]
            rows.append([mode, scene, f"mean views ≤ {tv}", fmt(v), *verdict(v, tv, " views")])
            rows.append([mode, scene, f"mean pose distance ≤ {tp} m", fmt(p, 3, " m"), *verdict(p, tp, " m", digits=3)])
        for scene in SCENES:
            runs = by_scene.get(scene, [])
            okf = vals(runs, "observable_known_fraction", 100)
            lo = min(okf) if okf else None
            complete = len(okf) == len(runs)
            m, how = verdict(lo, 100 * MIN_OBSERVABLE_KNOWN, " points", lower_is_better=False)
            if runs and not complete:
                m, how = "missed", f"{len(runs) - len(okf)} run(s) without the coverage oracle"
            rows.append([mode, scene, f"every run ≥ {100 * MIN_OBSERVABLE_KNOWN:.0f} % observable known",
                         fmt(lo, 2, " % (min)"), m, how])
            col = sum(int(num(r.get("collisions")) or 0) for r in runs) if runs else None
            rows.append([mode, scene, "0 collisions", "–" if col is None else str(col), *verdict(col, 0, " collisions", digits=0)])
            thr = sum(1 for r in runs if r.get("stop_reason") == "score_below_threshold") if runs else None
            need = MIN_THRESHOLD_STOPS if n_seeds == 6 else max(1, round(MIN_THRESHOLD_STOPS * n_seeds / 6))
            m, how = verdict(thr, need, " runs", lower_is_better=False, digits=0)
            rows.append([mode, scene, f"≥ {need} of {n_seeds} runs stop on score_below_threshold",
                         "–" if thr is None else f"{thr} of {len(runs)}", m, how])
            if mode == "default":
                ratios = [x for x in (ratio(r) for r in runs) if x is not None]
                med = st.median(ratios) if ratios else None
                rows.append([mode, scene, f"median camera path ≤ {MAX_PATH_RATIO}× pose distance", fmt(med, 2, "×"),
                             *verdict(med, MAX_PATH_RATIO, "×")])
            t = compute_times(runs)
            mx = max(t) if t else None
            rows.append([mode, scene, f"compute (sample + evaluate + plan) < {MAX_COMPUTE_S:.0f} s every iteration",
                         "–" if not t else f"max {mx:.2f} s, median {st.median(t):.2f} s", *verdict(mx, MAX_COMPUTE_S, " s")])
        rows[first:] = sorted(rows[first:], key=lambda r: SCENES.index(r[1]))  # stable: by scene
        for r in rows[first:]:
            if r[3] != "–":
                r[3] += short[r[1]]
    met = sum(1 for r in rows if r[4] == "met")
    return table(["mode", "scene", "target", "measured", "verdict", "margin"], rows), met, len(rows)


# ----------------------------------------------------------------------------------- strategies

def strategy_section(runs_dir):
    """`nbv compare`'s summary.md (its tables, headings one level down) and, per scene, where the
    default is not the fewest views to 95 % and which strategies do worse than random."""
    md_file = os.path.join(runs_dir, "compare", "summary.md")
    csv_file = os.path.join(runs_dir, "compare", "results.csv")
    if not os.path.exists(md_file) or not os.path.exists(csv_file):
        return [f"No `nbv compare` grid under `{runs_dir}/compare/` yet."]
    out = []
    with open(md_file) as fh:
        for line in fh.read().splitlines():
            if line.startswith("# "):
                continue  # the page has its own title
            out.append("#" + line if line.startswith("## ") else line)
    while out and not out[0].strip():
        out.pop(0)
    rows = []
    with open(csv_file) as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] != "error"]
    # A grid stopped before its end leaves summary.md from the last invocation that finished: say
    # which strategies have runs on disk that these tables do not summarise.
    summarised = {r["strategy"] for r in rows}
    on_disk = sorted({os.path.basename(d) for d in glob.glob(os.path.join(runs_dir, "compare", "runs", "*", "*"))
                      if os.path.isdir(d)} - summarised)
    if on_disk:
        out = [f"**Partial grid.** These tables summarise {', '.join(f'`{s}`' for s in sorted(summarised))} only: the "
               f"grid run stopped before its end, and the finished runs of {', '.join(f'`{s}`' for s in on_disk)} "
               "on disk are not summarised. The verdicts below compare the summarised strategies alone.", ""] + out
    out += ["", "### Verdicts", "",
            "Views to 95 % observable known, mean over the runs that reached it (k/n). A strategy that "
            "never reached it in some runs is counted by its reached runs only and shows k < n.", ""]
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    for scene in scenes:
        per = {}
        for r in rows:
            if r["scene"] == scene:
                per.setdefault(r["strategy"], []).append(r)

        def v95(name):
            rs = per.get(name, [])
            v = [float(r["views_to_95"]) for r in rs if r["views_to_95"] != ""]
            return (st.mean(v) if v else None), len(v), len(rs)

        def txt(name):
            m, k, n = v95(name)
            return f"`{name}` {'never' if m is None else f'{m:.2f}'} ({k}/{n})"

        d, dk, dn = v95("default")
        if d is None:
            out.append(f"- {scene}: the default has no runs that reached 95 %.")
        else:
            beaten = [n for n in per if n != "default" and v95(n)[0] is not None and v95(n)[0] <= d]
            if beaten:
                out.append(f"- {scene}: `default` {d:.2f} ({dk}/{dn}) is not the fewest: " + ", ".join(txt(n) for n in beaten)
                           + " need as few or fewer.")
            else:
                out.append(f"- {scene}: `default` {d:.2f} ({dk}/{dn}) needs fewer views than every other strategy run.")
        rnd = v95("random")
        if rnd[2]:
            worse = [n for n in per if n != "random" and (v95(n)[0] is None or (rnd[0] is not None and v95(n)[0] > rnd[0]))]
            out.append(f"  Worse than `random` ({txt('random')}): " + (", ".join(txt(n) for n in worse) if worse else "none") + ".")
    return out


# ----------------------------------------------------------------------------------- document

def open_scene_runs(root):
    """{scene: [summary.json of each seed]} of scripts/open_scenes.sh's run root."""
    out = {}
    root = pathlib.Path(root)
    if not root.is_dir():
        return out
    for scene in sorted(p for p in root.iterdir() if p.is_dir()):
        for run in sorted(scene.glob("seed_*")):
            f = run / "summary.json"
            if f.exists():
                out.setdefault(scene.name, []).append(json.loads(f.read_text()))
    return out


def open_scenes_section(root):
    """Issue 21's open scenes (scripts/open_scenes.sh): objects whose background lies beyond the
    point-cloud filter volume or nowhere, each beside its near-walls twin (the same objects with the
    background inside the filter volume), default mode. Markdown lines."""
    runs = open_scene_runs(root)
    if not runs:
        return [f"No open-scene runs under `{root}` yet (`bash scripts/open_scenes.sh`)."]
    rows, verdicts = [], []
    all_prec, far_ok, far_total = [], 0, 0
    for name, rs in runs.items():
        prec = [r["precision"] for s in rs for r in s.get("per_iteration", [])
                if r.get("visited") and r.get("precision") is not None]
        known = [s.get("observable_known_fraction") for s in rs]
        stops = sorted({s["stop_reason"] for s in rs})
        views = st.mean(s["views"] for s in rs)
        near = runs.get(name + "_near")
        rel = f"{views / st.mean(s['views'] for s in near):.2f}x" if near else "—"
        med = st.median(prec) if prec else None
        rows.append([f"`{name}`", len(rs), f"{views:.2f}", rel,
                     f"{st.mean(s['pose_distance_m'] for s in rs):.2f}",
                     fmt(100 * min(k for k in known if k is not None), 2, " %") if any(k is not None for k in known) else "—",
                     ", ".join(stops), fmt(100 * med, 1, " %") if med is not None else "—",
                     sum(s.get("collisions", 0) for s in rs)])
        if not name.endswith("_near"):
            all_prec += prec
            for s in rs:
                far_total += 1
                far_ok += (s.get("observable_known_fraction") or 0) >= 0.99 and s["stop_reason"] == "score_below_threshold"
            if near:
                verdicts.append(f"- `{name}`: mean views {views:.2f} = {rel} the near-walls twin's (target <= 1.25x): "
                                + ("met" if views <= 1.25 * st.mean(s['views'] for s in near) else "**missed**"))
    out = ["Default mode (`configs/default.yaml`, `map.far_points: carve`), scenes from `nbv generate-scene --layout "
           "open --seed N` and their `--walls near` twins (`_near`), plus the built-in `open_cell`, exploration seeds "
           "1-3 (`scripts/open_scenes.sh`, run by `scripts/results.sh`). **vs near**: mean views over the near twin's. "
           "**precision**: median over the chosen, visited views of all runs.", "",
           table(["scene", "runs", "views", "vs near", "pose distance m", "worst observable known", "stop reasons",
                  "median precision", "collisions"], rows), "", "Targets (issue 21):", ""]
    out.append(f"- every run of the far or wall-less scenes >= 99 % observable known and stopped on the threshold: "
               f"{far_ok} of {far_total}" + (" (met)" if far_ok == far_total else " (**missed**)"))
    out += verdicts
    if all_prec:
        m = st.median(all_prec)
        out.append(f"- median prediction precision of the chosen views on the far or wall-less scenes: {100 * m:.1f} % "
                   "(target >= 60 %): " + ("met" if m >= 0.6 else "**missed**"))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="?", default="runs/results", help="run directory root (default runs/results)")
    ap.add_argument("--out", default="docs/RESULTS.md", help="file to write ('-' for stdout)")
    ap.add_argument("--configs", default="configs", help="configs directory (ablations/*.yaml)")
    ap.add_argument("--seeds", default="1-6")
    ap.add_argument("--ablation-seeds", default="1-3", help="seeds of the ablation modes")
    a = ap.parse_args()
    seeds = parse_seeds(a.seeds)
    abl_seeds = parse_seeds(a.ablation_seeds)

    abl = ablation_modes(a.configs)
    modes = MAIN_MODES + [m for m, _, _ in abl]
    all_runs, pending = {}, []
    for mode in modes:
        by_scene, unfinished, missing = load_runs(a.runs, mode, abl_seeds if mode.startswith("ablation_") else seeds)
        all_runs[mode] = by_scene
        pending += [f"{mode}: {u}" for u in unfinished] + [f"{mode}: {m} (no run)" for m in missing]
    n_runs = sum(len(v) for by in all_runs.values() for v in by.values())
    mtimes = [r["_mtime"] for by in all_runs.values() for v in by.values() for r in v]
    when = (f"{time.strftime('%Y-%m-%d', time.localtime(min(mtimes)))} to "
            f"{time.strftime('%Y-%m-%d', time.localtime(max(mtimes)))}") if mtimes else "never (no finished runs)"
    off_protocol = protocol_note(all_runs)
    seeds_txt = ", ".join(str(s) for s in seeds)

    L = []
    w = L.append
    w("# Exploration results beside the paper's Table 1")
    w("")
    w("<!-- Generated by scripts/summarize_results.py from the runs under "
      f"{a.runs}/; edit the script, not this file. -->")
    w("")
    w("## Protocol")
    w("")
    w("Reproduce everything on this page with one command, `bash scripts/results.sh` (it needs a built "
      "`nbv`, `./build/apps/nbv/nbv` or `$NBV`, and python3). It runs `nbv compare --scenes "
      f"shelf_cabinet,occluded_chair,bin_picking --strategies all --seeds {a.seeds} --config configs/default.yaml "
      f"--out {a.runs}/compare` (every strategy on the three built-in scenes, one run per core, into "
      f"`{a.runs}/compare/runs/<scene>/<strategy>/seed_<N>/`), then one `nbv compare --strategies default "
      "--config configs/ablations/<name>.yaml` per ablation, and then this script, which rewrites this file "
      "from the run directories and `nbv compare`'s tables alone (`bash scripts/results.sh --summarize-only` "
      "does only that). `nbv compare` keeps a finished run (summary.json ok or failed) of the same effective "
      "configuration and redoes anything else (`--force` redoes everything); docs/COMPARE.md describes it.")
    w("")
    w("The protocol follows the paper's Table 1: six runs per scene (seeds 1-6"
      + ("" if seeds == [1, 2, 3, 4, 5, 6] else f"; this page was made with seeds {seeds_txt}") + "), 40 mm voxels, 150 "
      "candidate views per iteration, stop when the best score falls below 0.1 %. These values come from "
      "the configuration files; this script checks each run's recorded configuration against them and "
      "lists any run that departs. Modes:")
    w("")
    w("- `paper`: the `paper` strategy, `configs/paper.yaml`, the paper's algorithm as closely as the simulated world "
      "allows (the file's comments say what it keeps from the default and why).")
    w("- `default`: the `default` strategy, `configs/default.yaml`, the product's defaults, with the departures from "
      "the paper that the ablations below measure.")
    if abl:
        w(f"- {len(abl)} ablations, every `configs/ablations/*.yaml`: the default with one departure "
          "switched off or on (each file's first comment line says which), each measured on its own "
          f"with the same scenes and seeds {', '.join(str(x) for x in abl_seeds)} (fewer than the main modes' "
          "to keep the page's runs within the time of one session; compare an ablation with the "
          "default's runs of the same seeds, in the per-run table).")
    else:
        w("- ablations: every `configs/ablations/*.yaml` (none exist yet).")
    w("")
    if off_protocol:
        w("**Runs that depart from the protocol** (read from each run's recorded configuration):")
        w("")
        for b in off_protocol:
            w(f"- {b}")
    elif n_runs:
        w(f"Every one of the {n_runs} runs summarised here recorded 40 mm, 150 candidates and threshold 0.001 "
          "in its configuration.")
    w("")
    w("What the columns mean (docs/RUN_OUTPUT.md defines every field):")
    w("")
    w("- **views**: views visited, the poses the arm moved to (the paper's Table 1 \"iterations\"). "
      "**iterations**: loop iterations; one more than views when the loop decided to stop before "
      "moving (`stop.visit_final_view: false`, or the last planning failed).")
    w("- **pose distance**: Table 1's \"agglomerated distance between the visited poses\": the sum of the "
      "straight-line distances between successive camera optical centres of the visited views, from the "
      "start pose on. **camera path**: the length the camera's optical centre travelled along every "
      "executed, interpolated path; **path / pose** is their ratio per run.")
    w("- **observable known**: known voxels over the voxels the coverage oracle found observable (the "
      "true scene sensed, noise off, from 400 random collision-free reachable poses, as the run senses: its "
      "`sensor.no_return`, the arm rendered at each pose's joints, the run's self-filter). **views to 95 % / "
      "99 %**: visited views until the observable known fraction first reached that level (0: the start "
      "frame already did), mean ± sd over the runs that reached it, with how many did.")
    w("- **precision / recall**: of the chosen views' predictions, over the visited views of a run: voxels "
      "both predicted (expected) and revealed, over the voxels predicted (precision) or revealed (recall).")
    w("- **collisions**: states of the executed paths in which the arm touched the true scene (the "
      "simulator's ground-truth check, beside the planner's own on the map).")
    w("- **compute s / iteration**: sample + evaluate + plan of each iteration (moving and integrating "
      "are the robot's time), median and maximum over all iterations. `nbv compare` runs one exploration "
      "per core, each on one thread (results do not depend on the thread count), on a machine of "
      f"{os.cpu_count()} cores shared with other work, so these times include waiting for a core.")
    w("- mean ± sd: sample standard deviation over the runs, as the paper's.")
    w("")
    w(f"Runs measured {when}.")
    if pending:
        w("")
        w(f"**Not included** ({len(pending)}): " + "; ".join(pending[:40]) + (" …" if len(pending) > 40 else "") + ".")
    w("")
    for mode in MAIN_MODES:
        w(f"## Mode `{mode}` (`{MODE_CONFIG[mode]}`)")
        w("")
        w(table1(all_runs[mode]))
        w("")
        w(details(all_runs[mode]))
        w("")
    w("Paper: Santos et al. 2020, Table 1 (real UR10e, six runs per scene).")
    w("")
    w("## Strategies")
    w("")
    w("Every strategy of `nbv compare --list-strategies` (docs/COMPARE.md: each is a config overlay over "
      "configs/default.yaml; `paper` is configs/paper.yaml) on the three built-in scenes, same sampler, "
      "planner and stop rule, seeds " + seeds_txt + ". The coverage curves are in "
      f"`{a.runs}/compare/compare.html`.")
    w("")
    for line in strategy_section(a.runs):
        w(line)
    w("")
    t, met, total = targets(all_runs, len(seeds))
    w("## Targets")
    w("")
    w(f"{met} of {total} met. Views and pose distance compare the mean over the seeds; the margin is "
      "positive-sense (\"by\" = met with that much to spare).")
    w("")
    w(t)
    w("")
    w("## Open scenes: a background beyond the filter volume")
    w("")
    for line in open_scenes_section(os.path.join(a.runs, "open_scenes", "runs")):
        w(line)
    w("")
    w("## Ablations")
    w("")
    if abl:
        w("Each configuration is the default with one change; Δ is against the mean of the `default` mode's runs with the same seeds.")
    else:
        w("No `configs/ablations/*.yaml` exist yet; the table shows the default alone.")
    w("")
    w(ablations(all_runs, abl))
    w("")
    w("## Every run")
    w("")
    w(per_run(all_runs))
    w("")
    text = "\n".join(L)
    if a.out == "-":
        sys.stdout.write(text)
    else:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        tmp = a.out + ".tmp"
        with open(tmp, "w") as fh:
            fh.write(text)
        os.replace(tmp, a.out)
        print(f"wrote {a.out}: {n_runs} runs, {met} of {total} targets met"
              + (f", {len(pending)} runs not included" if pending else ""))


if __name__ == "__main__":
    main()
