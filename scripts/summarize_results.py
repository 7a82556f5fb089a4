#!/usr/bin/env python3
"""Prints the docs/RESULTS.md table (mean +- sd over seeds) from run directories OUT/<scene>_seed<N>/."""
import json, glob, statistics as st, sys, os
out = sys.argv[1]
print("| scene | runs | iterations | camera distance m | observable known % | known % | collisions | planning failures | stop reasons | compute s / iteration (median / max) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for scene in ["shelf_cabinet", "occluded_chair"]:
    runs = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out, scene + "_seed*/summary.json")))]
    runs = [r for r in runs if r.get("status") != "running"]  # finished runs only
    if not runs: continue
    def ms(k, scale=1.0):
        v = [r[k] * scale for r in runs]
        return f"{st.mean(v):.2f} +- {st.stdev(v) if len(v) > 1 else 0:.2f}"
    times = sorted((p["sample_ms"] + p["eval_ms"] + p["plan_ms"]) / 1000 for r in runs for p in r["per_iteration"])
    comp = f"{st.median(times):.2f} / {times[-1]:.2f}"
    reasons = {}
    for r in runs: reasons[r["stop_reason"]] = reasons.get(r["stop_reason"], 0) + 1
    print(f"| {scene} | {len(runs)} | {ms('iterations')} | {ms('camera_distance_m')} | {ms('observable_known_fraction', 100)} | "
          f"{ms('known_fraction', 100)} | {sum(r['collisions'] for r in runs)} | {sum(r['planning_failures'] for r in runs)} | "
          f"{', '.join(f'{k} x{v}' for k, v in reasons.items())} | {comp} |")
