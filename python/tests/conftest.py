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


# Two views of the small table from the front and the side (x y z qw qx qy qz, the CLI's order),
# looking down onto it.
VIEWS = ["0.30 0.0 1.10 0.6124 -0.3536 0.3536 -0.6124", "1.0 -0.75 1.05 0.9239 -0.3827 0 0"]


@pytest.fixture(scope="session")
def scans(tmp_path_factory):
    """Two `nbv render` frames of the small scene: [(dir, points, origin)]."""
    root = tmp_path_factory.mktemp("scans")
    out = []
    for i, pose in enumerate(VIEWS):
        d = root / f"view{i}"
        nbv_cli("render", "--scene", SCENE, "--pose", *pose.split(), "--out", d)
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
