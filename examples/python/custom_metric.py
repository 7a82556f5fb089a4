"""A custom information-gain metric, compared with `default` (Algorithm 1 + Eq. 2) and `uv`
(Delmerico et al.'s unobserved voxels) on two scenes.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/custom_metric.py [--seeds 1,2] [--out DIR]

The metric ranks each iteration's candidates; the stop rule stays Eq. 2 on the engine's scores,
as for every strategy of `nbv compare`. This one prefers views that reveal much and are near:
Eq. 2's score over (1 + travel in metres).
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.ticker import MaxNLocator

import nbv

# `nbv compare`'s uv strategy (libs/compare/src/strategies.cpp), appended to the base config.
UV_YAML = "evaluation:\n  type: uv\n  pixel_stride: 4\nscoring:\n  type: metric\n"


def near_and_rich(m, candidates):
    return candidates["score"] / (1.0 + candidates["travel_m"])


def configs(base, out):
    """The base config (None: the defaults) and uv's: the base's text with uv's sections added."""
    os.makedirs(out, exist_ok=True)
    uv = os.path.join(out, "uv.yaml")
    with open(uv, "w") as f:
        f.write((open(base).read() + "\n" if base else "") + UV_YAML)
    return {"default": base, "near_and_rich": base, "uv": uv}


def run(scene, name, seed, out, config):
    ranking = near_and_rich if name == "near_and_rich" else None
    e = nbv.Explorer(scene, config, out=os.path.join(out, os.path.splitext(os.path.basename(scene))[0], name, f"seed_{seed}"), seed=seed, ranking=ranking,
                     force=True)  # replaces an earlier run of the example
    s = e.run()
    return nbv.read_run(e.out), s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="shelf_cabinet,occluded_chair")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--config", default=None, help="base run config YAML without evaluation:/scoring: sections")
    ap.add_argument("--out", default="runs/python_metric")
    a = ap.parse_args()
    scenes, seeds = a.scenes.split(","), [int(s) for s in a.seeds.split(",")]
    names = ["default", "uv", "near_and_rich"]
    cfg = configs(a.config, a.out)
    fig, axes = plt.subplots(1, len(scenes), figsize=(6 * len(scenes), 4), squeeze=False)
    print(f"{'scene':16} {'strategy':14} {'seed':>4} {'views':>5} {'pose dist m':>11} {'observable known %':>18}")
    for ax, scene in zip(axes[0], scenes):
        for name in names:
            for seed in seeds:
                r, s = run(scene, name, seed, a.out, cfg[name])
                it = r["iterations"]
                visited = it["visited"] == 1
                okf = it["observable_known_fraction"][visited]
                print(f"{scene:16} {name:14} {seed:>4} {s['views']:>5} {s['pose_distance_m']:>11.2f} "
                      f"{100 * r['summary']['observable_known_fraction']:>18.1f}")
                ax.plot(range(1, len(okf) + 1), 100 * okf, marker="o", label=f"{name} seed {seed}")
        ax.set_title(scene)
        ax.set_xlabel("views")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel("observable known %")
        ax.grid(True, alpha=0.3)
        ax.legend()
    os.makedirs(a.out, exist_ok=True)
    png = os.path.join(a.out, "compare.png")
    fig.savefig(png, dpi=120, bbox_inches="tight")
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
