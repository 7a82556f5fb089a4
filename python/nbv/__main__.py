"""``python3 -m nbv explore``: `nbv explore`'s run with a Python ranking, the same command line
shape, so a comparison can run a researcher's metric as one more child command.

    python3 -m nbv explore --scene S --config F --seed N --out DIR --ranking package.module:function

    python3 -m nbv check-ranking package.module:function

``--ranking`` names a callable ``(map, candidates) -> utilities`` (docs/PYTHON.md) by module
path; without it the run is `nbv explore`'s. ``check-ranking`` only loads it (`nbv compare` does, before
any run of a ``py:`` strategy starts). Exit codes as `nbv explore`: 0 success, 1 the run
failed, 2 bad input.
"""
import argparse
import importlib
import sys

import nbv


def load_callable(spec):
    """``package.module:function`` -> the function (ValueError naming --ranking otherwise)."""
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"--ranking: expected package.module:function, got {spec!r}")
    try:
        fn = importlib.import_module(module_name)
        for part in attr.split("."):
            fn = getattr(fn, part)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"--ranking: cannot load {spec!r}: {e}") from e
    if not callable(fn):
        raise ValueError(f"--ranking: {spec!r} is not callable")
    return fn


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m nbv", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    ex = sub.add_parser("explore", help="explore a scene (simulation) with an optional Python ranking")
    ex.add_argument("--scene", default=None)
    ex.add_argument("--config", default=None)
    ex.add_argument("--seed", type=int, default=None)
    ex.add_argument("--out", required=True)
    ex.add_argument("--ranking", default=None, help="package.module:function ranking the candidates")
    ex.add_argument("--no-oracle", action="store_true")
    ex.add_argument("--cache-dir", default=None)
    ex.add_argument("--quiet", action="store_true")
    ex.add_argument("--force", action="store_true", help="delete a run directory already in --out")
    ck = sub.add_parser("check-ranking", help="load a ranking by module path and exit (2 when it cannot)")
    ck.add_argument("ranking", help="package.module:function")
    a = ap.parse_args(argv)
    if a.command == "check-ranking":
        try:
            load_callable(a.ranking)
        except ValueError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        return 0
    try:
        ranking = load_callable(a.ranking) if a.ranking else None
        e = nbv.Explorer(a.scene, a.config, out=a.out, seed=a.seed, oracle=not a.no_oracle,
                         cache_dir=a.cache_dir, ranking=ranking, force=a.force)
        s = e.run()
    except (ValueError, TypeError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # a disk that cannot be written: the run directory stays resumable
        print(f"error: {err}", file=sys.stderr)
        return 1
    if not a.quiet:
        print(f"finished: {s['stop_reason']} after {s['views']} views ({s['iterations']} iterations), "
              f"known {100 * s['final_stats']['known_fraction']:.1f}%, pose distance {s['pose_distance_m']:.2f} m")
    # As `nbv explore`: a failure of the world, an interruption or a collision fails the run.
    failed = s["stop_reason"] in ("error", "sensor_failure", "arm_failure", "interrupted")
    return 1 if failed or s["collisions"] > 0 else 0


if __name__ == "__main__":
    sys.exit(main())
