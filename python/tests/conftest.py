"""Shared fixtures: the nbv CLI the module is compared with, and the end-to-end tests' small
scene and fast config (tests/data, as tests/integration uses them)."""
import json
import os
import struct
import subprocess

import numpy as np
import pytest

SRC = os.environ.get("NBV_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("NBV_CLI", os.path.join(SRC, "build", "apps", "nbv", "nbv"))
SCENE = os.path.join(SRC, "tests", "data", "scene_small.yaml")
FAST = os.path.join(SRC, "tests", "data", "config_fast.yaml")


def nbv_cli(*args, check=True):
    """Runs the nbv CLI; returns its stdout (raises with the output on a failure when check)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"nbv {' '.join(map(str, args))} exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
    return r


def read_ply(path):
    """The vertices of a binary little-endian float x y z PLY (core's writePlyPoints)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    assert "binary_little_endian" in header, header
    n = int(next(l.split()[2] for l in header.splitlines() if l.startswith("element vertex")))
    return np.frombuffer(data[end:end + 12 * n], dtype="<f4").reshape(n, 3).astype(np.float32)


def render_origin(render_dir):
    with open(os.path.join(render_dir, "render.json")) as f:
        return np.array(json.load(f)["T_W_C"]["position"], dtype=float)


def look_at(position, target):
    """The optical frame at `position` looking at `target` (x right, y down, the world's z up):
    x y z qx qy qz qw."""
    p, t = np.asarray(position, float), np.asarray(target, float)
    z = (t - p) / np.linalg.norm(t - p)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.column_stack([x, y, z])
    # Shepperd's method: divide by the largest of the four components.
    t = np.trace(R)
    if t > 0:
        w = np.sqrt(1 + t) / 2
        q = [(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w), w]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        v = np.sqrt(1 + R[i, i] - R[j, j] - R[k, k]) / 2
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / (4 * v)]
        q[i], q[j], q[k] = v, (R[j, i] + R[i, j]) / (4 * v), (R[k, i] + R[i, k]) / (4 * v)
    return np.concatenate([p, q])


def cli_pose(pose):
    """The CLI's --pose order, x y z qw qx qy qz."""
    return [pose[0], pose[1], pose[2], pose[6], pose[3], pose[4], pose[5]]


# Two views of the small table (a box and a can on it), from the front and from the side.
VIEWS = [look_at([0.30, 0.0, 1.10], [1.0, 0.0, 0.45]), look_at([1.0, -0.75, 1.05], [1.0, 0.0, 0.45])]


@pytest.fixture(scope="session")
def scans(tmp_path_factory):
    """Two `nbv render` frames of the small scene: [(dir, points, origin)]."""
    root = tmp_path_factory.mktemp("scans")
    out = []
    for i, pose in enumerate(VIEWS):
        d = root / f"view{i}"
        nbv_cli("render", "--scene", SCENE, "--pose", *cli_pose(pose), "--out", d)
        out.append((str(d), read_ply(d / "cloud.ply"), render_origin(d)))
    return out


@pytest.fixture(scope="session")
def cli_map(scans, tmp_path_factory):
    """The CLI's map of the scans (`nbv integrate`), as .ot (full log-odds)."""
    path = tmp_path_factory.mktemp("cli_map") / "cli.ot"
    args = ["integrate", "--scene", SCENE, "--out", path]
    for d, _, _ in scans:
        args += ["--render", d]
    nbv_cli(*args)
    return str(path)
