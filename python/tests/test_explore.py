"""An exploration from Python equals `nbv explore`'s (same config and seed): poses.csv and
final.bt; step() gives the same run as run(); read_run reads the directory; a Python metric
that reproduces `uv` gives uv's run."""
import os
import re

import numpy as np
import pytest

import nbv
from conftest import FAST, SCENE, SRC, nbv_cli

# The uv strategy of `nbv compare` (libs/compare/src/strategies.cpp) over the fast test config.
UV_OVERLAY = "evaluation:\n  type: uv\n  pixel_stride: 4\nscoring:\n  type: metric\n"


def cli_explore(out, config=FAST, seed=7):
    nbv_cli("explore", "--scene", SCENE, "--config", config, "--seed", seed, "--no-oracle", "--no-report",
            "--quiet", "--out", out)
    return out


def same_run(a, b):
    ra, rb = open(os.path.join(a, "poses.csv")).read(), open(os.path.join(b, "poses.csv")).read()
    assert ra.count("\n") >= 2, "the run must visit a view"
    assert ra == rb
    assert open(os.path.join(a, "final.bt"), "rb").read() == open(os.path.join(b, "final.bt"), "rb").read()


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    return cli_explore(str(tmp_path_factory.mktemp("cli") / "run"))


def test_run_equals_cli(cli_run, tmp_path):
    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "py", seed=7, oracle=False)
    s = e.run()
    assert e.done and s["collisions"] == 0
    same_run(str(tmp_path / "py"), cli_run)
    assert len(e.records) == s["iterations"]
    run = nbv.read_run(tmp_path / "py")
    assert run["summary"]["views"] == s["views"] == len(run["poses"])
    np.testing.assert_allclose(np.linalg.norm(run["poses"][:, 3:], axis=1), 1, atol=1e-5)
    assert list(run["iterations"]["iteration"]) == list(range(s["iterations"]))
    # The record's chosen candidate is the view poses.csv has (up to IK precision).
    visited = [r for r in e.records if r["visited"]]
    chosen = np.array([r["candidates"]["poses"][r["chosen"]][:3] for r in visited])
    np.testing.assert_allclose(chosen, run["poses"][:, :3], atol=1e-3)


def declared_keys(*titles):
    """The keys of docs/RUN_OUTPUT.md's field tables under these titles, which are generated from
    the declarations (records.hpp)."""
    text = open(os.path.join(SRC, "docs", "RUN_OUTPUT.md")).read()
    keys = set()
    for title in titles:
        table = text[text.index(title):].split("\n\n")[1]
        keys |= set(re.findall(r"^\| `([a-z0-9_]+)`", table, re.M))
    return keys


def declared_record_keys():
    """The iteration record's declared keys: the iterations.csv columns and the iter_NNN.json keys."""
    keys = declared_keys("### iterations.csv columns", "### iterations/iter_NNN.json (IterationRecord)")
    return keys - {"cluster_labels_rle", "map_after_rle"}  # the writer's map encodings, no record fields


def test_a_record_has_every_declared_field(cli_run, tmp_path):
    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "py", seed=7, oracle=False)
    r = e.step()
    keys = declared_record_keys()
    assert {"iteration", "n_reachable", "clusters", "sampling", "camera_path"} <= keys
    assert keys <= set(r), f"declared but not in the record: {sorted(keys - set(r))}"
    assert r["n_reachable"] == len(r["candidates"]["score"])
    assert r["sampling"]["kept"] == r["n_reachable"]
    assert r["camera_path"].shape == (r["joint_path"].shape[0], 3)
    assert r["precision"] is None  # the run writer's judgement


def test_a_summary_has_every_declared_field(tmp_path):
    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "py", seed=7, oracle=False)
    s = e.run()
    keys = declared_keys("### summary.json totals (RunSummary)")
    assert {"iterations", "views", "pose_distance_m", "camera_rotation_rad", "known_fraction"} <= keys
    assert keys <= set(s), f"declared but not in the summary: {sorted(keys - set(s))}"
    assert isinstance(s["stop_reason"], str) and s["stop_reason"] != "none"
    assert s["known_fraction"] == s["final_stats"]["known_fraction"]
    run = nbv.read_run(tmp_path / "py")
    for key in ("views", "pose_distance_m", "camera_path_m", "camera_rotation_rad"):
        assert s[key] == pytest.approx(run["summary"][key]), key


def test_step_equals_run(cli_run, tmp_path):
    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "py", seed=7, oracle=False)
    records = []
    while not e.done:
        r = e.step()
        if r is not None:
            records.append(r)
            assert r["candidates"]["poses"].shape[1] == 7
            assert r["best_score"] == r["candidates"]["score"].max()
    same_run(str(tmp_path / "py"), cli_run)
    assert e.summary["iterations"] == len(records)
    with pytest.raises(ValueError, match="finished"):
        e.step()


def test_python_metric_reproduces_uv(tmp_path):
    config = tmp_path / "uv.yaml"
    config.write_text(open(FAST).read() + UV_OVERLAY)
    ref = cli_explore(str(tmp_path / "cli_uv"), config=str(config))
    calls = []

    def uv(m, candidates):
        # UV again, evaluated from Python on the loop's map: the same ranking as the engine's own.
        r = nbv.evaluate(m, candidates["poses"], config=str(config))
        calls.append(len(candidates["poses"]))
        return r["metric"]

    e = nbv.Explorer(SCENE, str(config), out=tmp_path / "py_uv", seed=7, oracle=False, ranking=uv)
    e.run()
    assert calls and len(calls) == e.summary["iterations"]
    same_run(str(tmp_path / "py_uv"), ref)


def test_python_metric_changes_the_run(cli_run, tmp_path):
    # The order the planner tries follows the callable: the fewest expected voxels first.
    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "worst", seed=7, oracle=False,
                     ranking=lambda m, c: -(c["n_first"] + c["n_posterior"]).astype(float))
    e.run()
    assert open(tmp_path / "worst" / "poses.csv").read() != open(os.path.join(cli_run, "poses.csv")).read()


def test_ranking_errors_surface_in_python(tmp_path):
    def broken(m, c):
        raise KeyError("my metric failed")

    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "a", seed=7, oracle=False, ranking=broken)
    with pytest.raises(KeyError, match="my metric failed"):
        e.run()
    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "b", seed=7, oracle=False, ranking=lambda m, c: [1.0])
    with pytest.raises(ValueError, match="ranking"):
        e.run()
    kept = []
    e = nbv.Explorer(SCENE, FAST, out=tmp_path / "c", seed=7, oracle=False,
                     ranking=lambda m, c: kept.append(m) or c["score"])
    e.step()
    with pytest.raises(ValueError, match="no longer valid"):
        kept[0].stats()
    with pytest.raises(TypeError, match="ranking"):
        e.set_ranking(3)


def test_bad_explorer_input(tmp_path):
    with pytest.raises(ValueError, match="no_such_scene"):
        nbv.Explorer("no_such_scene", FAST, out=tmp_path / "x", oracle=False)
    with pytest.raises(ValueError, match="stop.max_iterations|max_iterations"):
        nbv.Explorer(SCENE, {"stop": {"max_iterations": "many"}}, out=tmp_path / "y", oracle=False)
    with pytest.raises(FileNotFoundError, match="run_dir"):
        nbv.read_run(tmp_path / "nothing")
    with pytest.raises(FileNotFoundError, match="compare_dir"):
        nbv.compare_results(tmp_path / "nothing")


def test_a_run_directory_belongs_to_one_run(tmp_path):
    # The CLI's rule through SimulatedRun: a second Explorer on a held directory is refused naming
    # it and the holder's pid; a finished run lets go of it, and then a new run needs force.
    out = tmp_path / "held"
    e = nbv.Explorer(SCENE, FAST, out=out, seed=7, oracle=False)
    with pytest.raises(ValueError, match=re.escape(str(out)) + f".*pid {os.getpid()}"):
        nbv.Explorer(SCENE, FAST, out=out, seed=7, oracle=False)
    e.run()
    with pytest.raises(ValueError, match="--force"):
        nbv.Explorer(SCENE, FAST, out=out, seed=7, oracle=False)
    assert nbv.Explorer(SCENE, FAST, out=out, seed=7, oracle=False, force=True).run()["iterations"] >= 1


def test_module_path_ranking_from_the_command_line(cli_run, tmp_path):
    import subprocess
    import sys

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([os.path.dirname(__file__), env.get("PYTHONPATH", "")])
    cmd = [sys.executable, "-m", "nbv", "explore", "--scene", SCENE, "--config", FAST, "--seed", "7", "--no-oracle",
           "--quiet", "--out", str(tmp_path / "m")]
    r = subprocess.run(cmd + ["--ranking", "eq2_ranking:by_score"], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    same_run(str(tmp_path / "m"), cli_run)
    bad = subprocess.run(cmd[:-1] + [str(tmp_path / "n"), "--ranking", "eq2_ranking:nope"], env=env,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--ranking" in bad.stderr, bad.stderr


def test_stop_and_resume_gives_the_same_run(cli_run, tmp_path):
    # request_stop from inside the second iteration's ranking: the run stops there (the iteration
    # is dropped), and Explorer.resume continues it to the uninterrupted run.
    out = tmp_path / "r"
    holder = {}

    def stop_at_second(m, c):
        holder["n"] = holder.get("n", 0) + 1
        states = m.exploration_states()
        assert states.flags.owndata, "a lent map's states are a copy"
        if holder["n"] == 2:
            holder["e"].request_stop()
        return c["score"]

    e = nbv.Explorer(SCENE, FAST, out=out, seed=7, oracle=False, ranking=stop_at_second)
    holder["e"] = e
    s = e.run()
    assert s["stop_reason"] == "interrupted" and s["iterations"] == 1
    r = nbv.Explorer.resume(out)
    s = r.run()
    assert s["stop_reason"] != "interrupted"
    same_run(str(out), cli_run)
    with pytest.raises(FileNotFoundError, match="run_dir"):
        nbv.Explorer.resume(tmp_path / "nothing")


def _interrupt_from_a_thread(e):
    """SIGINT to this process once the loop has recorded its first iteration: the loop runs
    without the GIL, so the signal lands while the engine works."""
    import signal
    import threading
    import time

    def watch():
        while len(e.records) < 1:
            time.sleep(0.002)
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=watch, daemon=True)
    t.start()
    return t


@pytest.mark.parametrize("where", ["engine", "ranking"])
def test_ctrl_c_stops_at_an_iteration_boundary_and_resumes(cli_run, tmp_path, where):
    # Ctrl-C while the engine runs (polled between iterations) or while Python runs the ranking
    # callback: run() raises KeyboardInterrupt, the summary says interrupted, and Explorer.resume
    # continues the directory into the uninterrupted run.
    import json
    import signal

    out = tmp_path / "r"
    calls = []

    def ranking(m, c):
        calls.append(1)
        if where == "ranking" and len(calls) == 2:
            signal.raise_signal(signal.SIGINT)
        return c["score"]

    # No Python runs in the loop's thread in the engine case: the signal is seen between iterations.
    e = nbv.Explorer(SCENE, FAST, out=out, seed=7, oracle=False, ranking=ranking if where == "ranking" else None)
    watcher = _interrupt_from_a_thread(e) if where == "engine" else None
    with pytest.raises(KeyboardInterrupt):
        e.run()
    if watcher:
        watcher.join()
    summary = json.load(open(out / "summary.json"))
    assert summary["status"] == "interrupted" and e.summary["stop_reason"] == "interrupted"
    assert 1 <= e.summary["iterations"] < 4
    s = nbv.Explorer.resume(out).run()
    assert s["stop_reason"] != "interrupted"
    same_run(str(out), cli_run)
