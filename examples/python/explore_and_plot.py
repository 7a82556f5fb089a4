"""Explores a scene with the built-in simulator and plots the known fraction against views.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/explore_and_plot.py [--scene S] [--out DIR]

Writes DIR (a run directory, as `nbv explore`) and DIR/coverage.png.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
from matplotlib.ticker import MaxNLocator

import nbv


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="shelf_cabinet")
    ap.add_argument("--config", default=None, help="run config YAML (default: the documented defaults)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="runs/python_explore")
    a = ap.parse_args()

    explorer = nbv.Explorer(a.scene, a.config, out=a.out, seed=a.seed, force=True)  # replaces an earlier run there
    while not explorer.done:
        r = explorer.step()
        if r is not None:
            print(f"iteration {r['iteration']}: best score {r['best_score']:.4f}, "
                  f"known {100 * r['stats_after']['known_fraction']:.1f} %")
    print(f"stopped: {explorer.summary['stop_reason']} after {explorer.summary['views']} views")

    run = nbv.read_run(a.out)
    it = run["iterations"]
    visited = it["visited"] == 1
    views = range(1, int(visited.sum()) + 1)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(views, 100 * it["known_fraction"][visited], marker="o", label="known")
    if "observable_known_fraction" in it and not isinstance(it["observable_known_fraction"], list):
        ax.plot(views, 100 * it["observable_known_fraction"][visited], marker="s", label="observable known")
    ax.set_xlabel("views")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("% of the exploration volume")
    ax.set_title(f"{a.scene}, seed {a.seed}")
    ax.grid(True, alpha=0.3)
    ax.legend()
    png = os.path.join(a.out, "coverage.png")
    fig.savefig(png, dpi=120, bbox_inches="tight")
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
