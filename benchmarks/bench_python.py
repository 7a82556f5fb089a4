"""What the Python door costs (docs/PYTHON.md, Benchmarks; issue 26's targets).

1. evaluate: one `nbv.evaluate` call on 150 poses, wall time in Python against the engine's own
   time inside the same call (`evaluate_ms`: the evaluation context and evaluateAll), at each
   resolution. The difference is the binding's per-call overhead: config parsing, Eq. 2's
   volumes, the pose and result arrays. Target: under 5 % of the engine's time.
2. ranking: the same exploration stepped from Python without a ranking (the engine's `default`)
   and with a Python ranking that returns Eq. 2's score (the same run, so the same work per
   iteration). The per-iteration difference minus the callable's own Python time is what the
   door adds (the candidates' arrays, the lent map). Target: about zero.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/bench_python.py [--resolutions 0.04 0.02]
        [--repeats 5] [--scene shelf_cabinet] [--json]

Medians over --repeats calls (evaluate) and over iterations x repeats (ranking).
"""
import argparse
import json
import statistics
import sys
import tempfile
import time

import nbv


def map_after_one_iteration(scene, config, seed):
    """The exploration's map after its start frame and first iteration (kept alive with it)."""
    e = nbv.Explorer(scene, config, out=tempfile.mkdtemp(prefix="nbv_bench_"), seed=seed, oracle=False)
    e.step()
    return e


def bench_evaluate(scene, resolution, repeats, seed):
    config = {"map": {"resolution_m": resolution}}
    e = map_after_one_iteration(scene, config, seed)
    views = nbv.sample_views(e.map, scene=scene, config=config, rng_seed=1)
    poses = views["poses"][:150]
    wall, engine = [], []
    nbv.evaluate(e.map, poses, config=config)  # warm caches and the thread pool
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = nbv.evaluate(e.map, poses, config=config)
        wall.append(1000 * (time.perf_counter() - t0))
        engine.append(r["evaluate_ms"])
    overhead = [w - c for w, c in zip(wall, engine)]
    return {"case": "evaluate", "scene": scene, "resolution_m": resolution, "poses": len(poses),
            "wall_ms": statistics.median(wall), "engine_ms": statistics.median(engine),
            "overhead_ms": statistics.median(overhead),
            "overhead_pct": 100 * statistics.median(overhead) / statistics.median(engine)}


def step_times(scene, config, seed, ranking):
    """Wall time of each step() of one run, and of the ranking's own Python time per iteration."""
    own = []

    def timed(m, c):
        t0 = time.perf_counter()
        u = ranking(m, c)
        own.append(1000 * (time.perf_counter() - t0))
        return u

    e = nbv.Explorer(scene, config, out=tempfile.mkdtemp(prefix="nbv_bench_"), seed=seed, oracle=False,
                     ranking=timed if ranking else None)
    e.step()  # the start frame and the first iteration: set-up costs stay out of the figures
    own.clear()
    times = []
    while not e.done:
        t0 = time.perf_counter()
        e.step()
        times.append(1000 * (time.perf_counter() - t0))
    return times, own, open(e.out + "/poses.csv").read()


def bench_ranking(scene, resolution, repeats, seed):
    config = {"map": {"resolution_m": resolution}}
    paired, own_all, base_all = [], [], []
    for _ in range(repeats):
        base, _, poses_a = step_times(scene, config, seed, None)
        py, own, poses_b = step_times(scene, config, seed, lambda m, c: c["score"])
        if poses_a != poses_b:
            raise SystemExit("the Eq. 2 ranking changed the run: the comparison is not like for like")
        # The last step may stop before ranking; pair the iterations both ran in full.
        n = min(len(base), len(py), len(own))
        paired += [py[i] - base[i] - own[i] for i in range(n)]
        own_all += own[:n]
        base_all += base[:n]
    return {"case": "ranking", "scene": scene, "resolution_m": resolution, "iterations": len(paired),
            "default_iteration_ms": statistics.median(base_all), "python_own_ms": statistics.median(own_all),
            "door_ms": statistics.median(paired),
            "door_pct": 100 * statistics.median(paired) / statistics.median(base_all)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="shelf_cabinet")
    ap.add_argument("--resolutions", type=float, nargs="+", default=[0.04, 0.02])
    ap.add_argument("--ranking-resolution", type=float, default=0.04)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", action="store_true", help="one JSON object per line")
    a = ap.parse_args(argv)
    rows = [bench_evaluate(a.scene, r, a.repeats, a.seed) for r in a.resolutions]
    rows.append(bench_ranking(a.scene, a.ranking_resolution, max(1, a.repeats // 2), a.seed))
    for row in rows:
        if a.json:
            print(json.dumps(row))
        elif row["case"] == "evaluate":
            print(f"evaluate {row['scene']} {1000 * row['resolution_m']:.0f} mm, {row['poses']} poses: "
                  f"wall {row['wall_ms']:.1f} ms, engine {row['engine_ms']:.1f} ms, "
                  f"overhead {row['overhead_ms']:.2f} ms = {row['overhead_pct']:.2f} %")
        else:
            print(f"ranking {row['scene']} {1000 * row['resolution_m']:.0f} mm, {row['iterations']} iterations: "
                  f"default iteration {row['default_iteration_ms']:.1f} ms, Python callable {row['python_own_ms']:.2f} ms, "
                  f"door (above default + callable) {row['door_ms']:.2f} ms = {row['door_pct']:.2f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
