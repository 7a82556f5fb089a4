"""The map from Python equals the CLI's on the same scans, voxel for voxel; bad input raises."""
import math
import os

import numpy as np
import pytest

import nbv
from conftest import FAST, SCENE, nbv_cli


def python_map(scans):
    m = nbv.OccupancyMap(FAST, scene=SCENE)
    for _, points, origin in scans:
        stats = m.integrate(points, origin)
        assert stats["points_in"] == len(points)
    return m


def test_scans_see_the_table(scans):
    for _, points, _ in scans:
        assert len(points) > 1000


def test_map_equals_cli_voxel_for_voxel(scans, cli_map, tmp_path):
    m = python_map(scans)
    ref = nbv.OccupancyMap.load(cli_map, FAST, scene=SCENE)
    states, ref_states = m.exploration_states(), ref.exploration_states()
    assert states.shape == ref_states.shape
    assert (states == 1).sum() > 100 and (states == 2).sum() > 10, "the scans must carve and hit"
    np.testing.assert_array_equal(states, ref_states)
    # Every exploration voxel's log-odds, through the vectorised queries at the voxel centres.
    g = m.grid
    lo = np.array(g["min_index"])
    idx = np.stack(np.meshgrid(*[np.arange(lo[i], lo[i] + g["dims"][i]) for i in range(3)], indexing="ij"), -1)
    centres = m.voxel_center(idx.reshape(-1, 3))
    np.testing.assert_array_equal(m.state(centres), ref.state(centres))
    np.testing.assert_array_equal(m.log_odds(centres), ref.log_odds(centres))
    # And the file: the same bytes as the CLI's (the whole filter volume, full log-odds).
    mine = tmp_path / "py.ot"
    m.save(str(mine))
    assert mine.read_bytes() == open(cli_map, "rb").read()
    assert m.stats() == ref.stats()


def test_states_view_is_zero_copy_and_follows_the_map(scans):
    m = nbv.OccupancyMap(FAST, scene=SCENE)
    view = m.exploration_states()
    assert not view.flags.writeable and not view.flags.owndata
    assert (view == 0).all()
    _, points, origin = scans[0]
    m.integrate(points, origin)
    assert (view != 0).any(), "the view shows the engine's array, not a copy"
    del m
    assert view.sum() > 0  # the view keeps the map alive


def test_unknown_voxels_and_clusters(scans):
    m = python_map(scans)
    unknown = m.unknown_voxels()
    assert unknown.dtype == np.int32 and unknown.shape[1] == 3
    assert len(unknown) == m.stats()["unknown"]
    centres = m.voxel_center(unknown)
    assert (m.state(centres) == 0).all()
    clusters = m.clusters()
    assert sum(len(c["voxels"]) for c in clusters) == len(unknown)
    sizes = [len(c["voxels"]) for c in clusters]
    assert sizes == sorted(sizes, reverse=True)


def test_bt_round_trip(scans, tmp_path):
    m = python_map(scans)
    p = str(tmp_path / "m.bt")
    m.save(p)
    back = nbv.OccupancyMap.load(p, FAST, scene=SCENE)
    np.testing.assert_array_equal(back.exploration_states(), m.exploration_states())


def test_bad_input_names_the_argument(scans, tmp_path):
    m = nbv.OccupancyMap(FAST, scene=SCENE)
    _, points, origin = scans[0]
    with pytest.raises(TypeError, match="points.*float32"):
        m.integrate(points.astype(np.float64), origin)
    with pytest.raises(ValueError, match=r"points.*\(N,3\)"):
        m.integrate(points[:, :2].copy(), origin)
    with pytest.raises(TypeError, match="points"):
        m.integrate("not an array", origin)
    with pytest.raises(ValueError, match="origin.*not finite"):
        m.integrate(points, [math.nan, 0, 1])
    with pytest.raises(ValueError, match="origin.*3 numbers"):
        m.integrate(points, [0, 1])
    with pytest.raises(ValueError, match="xyz"):
        m.state(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="xyz.*not finite"):
        m.state(np.array([[0, 0, math.inf]]))
    with pytest.raises(FileNotFoundError, match="path.*missing.bt"):
        nbv.OccupancyMap.load(str(tmp_path / "missing.bt"), FAST, scene=SCENE)
    with pytest.raises(FileNotFoundError, match="config.*nope.yaml"):
        nbv.OccupancyMap(str(tmp_path / "nope.yaml"), scene=SCENE)
    with pytest.raises(ValueError, match="map.resolution_m|resolution_m"):
        nbv.OccupancyMap({"map": {"resolution_m": -1}}, scene=SCENE)
    with pytest.raises(ValueError, match="map.*reslution"):
        nbv.OccupancyMap({"map": {"reslution": 0.02}}, scene=SCENE)
    with pytest.raises(ValueError, match="volume"):
        nbv.OccupancyMap(volume=([0, 0, 0], [1, 1, math.nan]))
    bad = tmp_path / "bad.bt"
    bad.write_bytes(b"# Octomap OcTree binary file\nnonsense")
    with pytest.raises(ValueError, match="bad.bt"):
        nbv.OccupancyMap.load(str(bad), FAST, scene=SCENE)
