"""nbv-explorer from Python (docs/PYTHON.md).

Units and frames follow REP-103: metres, radians, the world frame W; a pose is the camera's
optical frame (z forward, x right, y down) in W as ``x y z qx qy qz qw`` (geometry_msgs order,
unlike the CLI's ``--pose x y z qw qx qy qz``).
"""
import csv
import json
import os
import tempfile

import numpy as np

from ._nbv import InputError, OccupancyMap, _Explorer, evaluate, sample_views

__all__ = ["InputError", "OccupancyMap", "Explorer", "evaluate", "sample_views", "read_run", "compare_results"]


class Explorer:
    """A simulated exploration of a built-in scene or scene file with its run directory, the same
    orchestration as ``nbv explore`` (the same config and seed give the same poses.csv and final.bt).

    scene: a built-in name or a scene YAML (default shelf_cabinet); config: None, a YAML path or a
    dict of the same keys; out: the run directory (default: a new temporary directory); seed
    overrides config's; oracle: judge coverage with the coverage oracle; cache_dir: where cached
    oracles live (default as ``nbv explore``). ranking: a callable ``(map, candidates) ->
    utilities`` ranking every iteration's candidates (see set_ranking). force: delete a run
    directory already in ``out`` (as ``nbv explore --force``).

    The run directory belongs to this Explorer while it lives (the rule of ``nbv explore --out``,
    docs/RUN_OUTPUT.md): ValueError naming it when another run holds it (with that run's pid) or
    when it is not empty and not this run's. A disk that cannot be written raises OSError, and the
    directory stays resumable (Explorer.resume).
    """

    def __init__(self, scene=None, config=None, out=None, seed=None, oracle=True, cache_dir=None, ranking=None,
                 force=False):
        self.out = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="nbv_run_")
        self._run = _Explorer(scene, config, self.out, seed, oracle, cache_dir, force)
        if ranking is not None:
            self.set_ranking(ranking)

    @classmethod
    def resume(cls, run_dir, cache_dir=None):
        """Continues an interrupted run directory with its own scene, config and seed."""
        self = cls.__new__(cls)
        self.out = os.fspath(run_dir)
        if not os.path.isdir(self.out):
            raise FileNotFoundError(f"run_dir: no such directory: {self.out}")
        self._run = _Explorer(self.out, cache_dir)
        return self

    def run(self):
        """Runs to a stop condition; returns the summary dict."""
        return self._run.run()

    def step(self):
        """One iteration (the first call takes the first frame too); returns its record dict, or
        None when the run stopped before recording one. ``done`` tells when the run has ended."""
        return self._run.step()

    def set_ranking(self, ranking):
        """Ranks each iteration's candidates by ``ranking(map, candidates)``: ``map`` is the
        exploration's map (valid only during the call), ``candidates`` a dict of columns in sampling
        order (poses (K,7), joints (K,dof), n_first, n_posterior, score (Eq. 2), metric (NaN
        without a metric evaluator), travel_m, cluster); it returns K utilities, best highest. The
        stop rule stays Eq. 2 on the engine's scores. None restores the configured ranking."""
        self._run.set_ranking(ranking)

    def request_stop(self):
        self._run.request_stop()

    @property
    def map(self):
        """The exploration's current map (read-only; valid while this Explorer lives)."""
        return self._run.map

    @property
    def records(self):
        """The records of the iterations run by this object, in order."""
        return self._run.records

    @property
    def summary(self):
        return self._run.summary

    @property
    def done(self):
        return self._run.done


def _number(cell):
    if cell == "":
        return None
    try:
        return int(cell)
    except ValueError:
        try:
            return float(cell)
        except ValueError:
            return cell


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    columns = {}
    for j, name in enumerate(header):
        values = [_number(r[j]) if j < len(r) else None for r in body]
        if all(isinstance(v, (int, float)) for v in values):
            columns[name] = np.array(values, dtype=float if any(isinstance(v, float) for v in values) else np.int64)
        else:
            columns[name] = values
    return columns


def read_run(run_dir):
    """Reads a run directory (docs/RUN_OUTPUT.md): summary (summary.json), iterations (columns of
    iterations.csv as numpy arrays), poses ((V,7) x y z qx qy qz qw of the visited views), pose_scores,
    joints ((V,dof)), and the paths of final.bt and config.yaml. FileNotFoundError naming the file."""
    run_dir = os.fspath(run_dir)
    summary_path = os.path.join(run_dir, "summary.json")
    if not os.path.isfile(summary_path):
        raise FileNotFoundError(f"run_dir: no summary.json in {run_dir}")
    with open(summary_path) as f:
        summary = json.load(f)
    out = {"dir": run_dir, "summary": summary, "iterations": {}, "poses": np.zeros((0, 7)),
           "pose_scores": np.zeros(0), "pose_iterations": np.zeros(0, dtype=np.int64), "joints": np.zeros((0, 0))}
    it_path = os.path.join(run_dir, "iterations.csv")
    if os.path.isfile(it_path):
        out["iterations"] = _read_csv(it_path)
    poses_path = os.path.join(run_dir, "poses.csv")
    if os.path.isfile(poses_path):
        with open(poses_path, newline="") as f:
            rows = [r for r in csv.reader(f)][1:]
        a = np.array([[float(x) for x in r] for r in rows]) if rows else np.zeros((0, 9))
        if len(a):
            # poses.csv is x y z qw qx qy qz; the module's order is x y z qx qy qz qw.
            out["poses"] = np.column_stack([a[:, 1:4], a[:, 5:8], a[:, 4]])
            out["pose_scores"] = a[:, 8]
            out["pose_iterations"] = a[:, 0].astype(np.int64)
            out["joints"] = a[:, 9:]
    for name in ("final.bt", "config.yaml", "report.html"):
        p = os.path.join(run_dir, name)
        out[name.replace(".", "_")] = p if os.path.isfile(p) else None
    return out


def compare_results(compare_dir):
    """Reads an ``nbv compare`` directory (docs/COMPARE.md): rows (results.csv as a list of dicts,
    numbers converted, empty cells None), columns (the same as numpy arrays where numeric) and
    summary_md (summary.md's text, or None)."""
    compare_dir = os.fspath(compare_dir)
    path = os.path.join(compare_dir, "results.csv")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"compare_dir: no results.csv in {compare_dir}")
    with open(path, newline="") as f:
        rows = [{k: _number(v) for k, v in r.items()} for r in csv.DictReader(f)]
    md = os.path.join(compare_dir, "summary.md")
    summary_md = open(md).read() if os.path.isfile(md) else None
    return {"rows": rows, "columns": _read_csv(path), "summary_md": summary_md}
