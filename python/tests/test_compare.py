"""`nbv compare` runs a Python strategy by module path (py:module:function@base) in the same
grid as the built-in ones: a Python `uv` gives the uv cell's run."""
import os
import subprocess

import nbv
from conftest import CLI, FAST, SCENE
from test_explore import same_run


def compare(out, strategies, env):
    return subprocess.run([CLI, "compare", "--scenes", SCENE, "--strategies", strategies, "--seeds", "7",
                           "--config", FAST, "--jobs", "2", "--out", str(out)], env=env, capture_output=True, text=True)


def test_python_strategy_in_the_grid_equals_its_builtin(tmp_path):
    out = tmp_path / "cmp"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([os.path.dirname(__file__), env.get("PYTHONPATH", "")])
    env["NBV_CACHE_DIR"] = str(tmp_path / "cache")
    env["NBV_TEST_UV_CONFIG"] = str(out / "configs" / "uv.yaml")
    env["NBV_TEST_CALLS"] = str(tmp_path / "calls")
    r = compare(out, "uv,py:uv_ranking:uv@uv", env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "calls").read_text().count("\n") >= 1, "the Python cell ranked with Python"
    runs = out / "runs" / "scene_small"
    same_run(str(runs / "py:uv_ranking:uv@uv" / "seed_7"), str(runs / "uv" / "seed_7"))
    rows = nbv.compare_results(out)["rows"]
    assert sorted(row["strategy"] for row in rows) == ["py:uv_ranking:uv@uv", "uv"]
    a, b = (next(row for row in rows if row["strategy"] == s) for s in ("uv", "py:uv_ranking:uv@uv"))
    assert a["views"] == b["views"] and a["observable_known_fraction"] == b["observable_known_fraction"]
    assert "py:uv_ranking:uv@uv" in (out / "summary.md").read_text()

    # A ranking that does not load fails the command before any run, naming the strategy.
    bad = compare(tmp_path / "bad", "uv,py:uv_ranking:nope", env)
    assert bad.returncode == 2, bad.stdout + bad.stderr
    assert "py:uv_ranking:nope" in bad.stderr and "nope" in bad.stderr
    assert not (tmp_path / "bad" / "runs").exists()
