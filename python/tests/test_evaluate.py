"""nbv.evaluate equals `nbv evaluate` on the same map and poses; sample_views gives valid poses."""
import json
import math

import numpy as np
import pytest

import nbv
from conftest import FAST, SCENE, cli_pose, look_at, nbv_cli

# Camera poses x y z qx qy qz qw (the module's order) around the table.
POSES = np.array([look_at([0.30, 0.0, 1.10], [1.0, 0.0, 0.45]), look_at([1.0, -0.75, 1.05], [1.0, 0.0, 0.45]),
                  look_at([1.0, 0.75, 1.05], [1.0, 0.1, 0.5]), look_at([0.5, 0.3, 0.9], [1.1, -0.1, 0.55])])


def cli_evaluate(map_path, pose, method=None, tmp_path=None):
    args = ["evaluate", "--scene", SCENE, "--map", map_path, "--json", "--config", FAST, "--pose"]
    args += cli_pose(pose)
    return json.loads(nbv_cli(*args).stdout)


@pytest.mark.parametrize("method", [None])
def test_evaluate_equals_cli(cli_map, method):
    m = nbv.OccupancyMap.load(cli_map, FAST, scene=SCENE)
    r = nbv.evaluate(m, POSES, config=FAST, method=method, voxels=True)
    assert r["evaluator"] == "voxel_sorting"
    assert (r["n_first"] + r["n_posterior"]).max() > 0, "some pose must expect something"
    for k, pose in enumerate(POSES):
        ref = cli_evaluate(cli_map, pose)
        assert r["n_first"][k] == ref["n_first"], k
        assert r["n_posterior"][k] == ref["n_posterior"], k
        assert r["score"][k] == pytest.approx(ref["score"], rel=1e-12, abs=1e-15), k
        assert r["rays_cast"][k] == ref["rays_cast"], k
        assert len(r["expected_voxels"][k]) == r["n_first"][k] + r["n_posterior"][k]
    assert r["unknown_outer_m3"] == pytest.approx(ref["unknown_outer_m3"], rel=1e-12)


def test_per_pixel_and_metric_methods(cli_map):
    m = nbv.OccupancyMap.load(cli_map, FAST, scene=SCENE)
    pp = nbv.evaluate(m, POSES, config=FAST, method="per_pixel")
    assert pp["evaluator"] != "voxel_sorting"
    assert np.isnan(pp["metric"]).all()
    uv = nbv.evaluate(m, POSES, config={"evaluation": {"pixel_stride": 4}}, method="uv")
    assert np.isfinite(uv["metric"]).all()


def test_evaluate_bad_input(cli_map):
    m = nbv.OccupancyMap.load(cli_map, FAST, scene=SCENE)
    bad = POSES.copy()
    bad[2, 1] = math.nan
    with pytest.raises(ValueError, match="poses: row 2 is not finite"):
        nbv.evaluate(m, bad)
    with pytest.raises(ValueError, match=r"poses.*\(K,7\)"):
        nbv.evaluate(m, POSES[:, :6])
    with pytest.raises(TypeError, match="poses"):
        nbv.evaluate(m, "x")
    with pytest.raises(TypeError, match="poses.*dtype"):
        nbv.evaluate(m, np.array([["a"] * 7]))
    zero = POSES[:1].copy()
    zero[0, 3:] = 0
    with pytest.raises(ValueError, match="poses: row 0 has a zero quaternion"):
        nbv.evaluate(m, zero)
    with pytest.raises(ValueError, match="evaluation.type|method"):
        nbv.evaluate(m, POSES, method="no_such_method")


def test_sample_views(cli_map):
    m = nbv.OccupancyMap.load(cli_map, FAST, scene=SCENE)
    s = nbv.sample_views(m, SCENE, FAST, rng_seed=3)
    k = len(s["poses"])
    assert 0 < k <= 40 + len(s["clusters"])
    assert s["joints"].shape == (k, 6) and s["cluster"].shape == (k,)
    np.testing.assert_allclose(np.linalg.norm(s["poses"][:, 3:], axis=1), 1, atol=1e-9)
    again = nbv.sample_views(m, SCENE, FAST, rng_seed=3)
    np.testing.assert_array_equal(again["poses"], s["poses"])
    other = nbv.sample_views(m, SCENE, FAST, rng_seed=4)
    assert not np.array_equal(other["poses"], s["poses"])
    # The sampled poses evaluate like any others.
    r = nbv.evaluate(m, s["poses"], config=FAST)
    assert r["score"].shape == (k,)
    with pytest.raises(ValueError, match="joints"):
        nbv.sample_views(m, SCENE, FAST, joints=[0, 1])
