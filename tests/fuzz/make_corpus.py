#!/usr/bin/env python3
"""Builds the seed corpora of tests/fuzz/corpus from the project's own files.

Run from anywhere: python3 tests/fuzz/make_corpus.py. Seeds are named seed_*; inputs kept from a
crash (regression inputs) are named crash_* and are never touched here.
"""
import glob
import json
import os
import shutil
import struct

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")
SEP = b"\n=====\n"  # part separator of the report target


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def scenes():
    files = glob.glob(os.path.join(ROOT, "scenes", "*.yaml")) + [
        os.path.join(ROOT, "tests", "data", "scene_small.yaml"),
        os.path.join(ROOT, "tests", "browser", "fixture", "run", "scene.yaml")]
    for i, f in enumerate(sorted(files)):
        put("scene_yaml", "%02d_%s" % (i, os.path.basename(f)), read(f))


def configs():
    files = glob.glob(os.path.join(ROOT, "configs", "*.yaml")) + \
        glob.glob(os.path.join(ROOT, "configs", "ablations", "*.yaml")) + \
        [os.path.join(ROOT, "tests", "data", "config_fast.yaml")]
    for i, f in enumerate(sorted(files)):
        put("run_config", "%02d_%s" % (i, os.path.basename(f)), read(f))


def ply():
    pts = [(0.0, 0.0, 0.0), (0.1, -0.2, 0.3), (1.5, 2.5, -3.5)]
    head = "ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    put("ply", "binary.ply", (head % len(pts)).encode() + b"".join(struct.pack("<3f", *p) for p in pts))
    ascii_head = "ply\nformat ascii 1.0\ncomment from tests/fuzz\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"
    put("ply", "ascii.ply", (ascii_head % len(pts)).encode() + "".join("%g %g %g 1\n" % p for p in pts).encode())
    # The occupied-voxel export of a map (OccupancyMap::exportOccupiedPly) uses the binary layout.


# --- OctoMap files (format of octomap's AbstractOcTree::write / writeBinary) -------------------
def bt_file(res, leaves_occupied):
    """A chain from the root down to one depth-15 node with eight leaf children."""
    body = b""
    # Root child 7 (+x+y+z), then child 0 down to depth 15: 15 inner nodes with one inner child.
    for depth in range(15):
        child = 7 if depth == 0 else 0
        lo = (3 << (2 * child)) if child < 4 else 0  # bit pair 11: inner node
        hi = (3 << (2 * (child - 4))) if child >= 4 else 0
        body += bytes([lo, hi])
    lo = hi = 0
    for i in range(8):
        # octomap: bit [2i] = 0, [2i+1] = 1 occupied leaf; [2i] = 1, [2i+1] = 0 free leaf
        pair = 2 if leaves_occupied[i] else 1
        if i < 4:
            lo |= pair << (2 * i)
        else:
            hi |= pair << (2 * (i - 4))
    body += bytes([lo, hi])
    size = 16 + 8
    head = ("# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
            "id OcTree\nsize %d\nres %s\ndata\n" % (size, res)).encode()
    return head + body


def ot_file(res, logodds):
    body = b""
    for depth in range(15):
        child = 7 if depth == 0 else 0
        body += struct.pack("<f", max(logodds)) + bytes([1 << child])
    body += struct.pack("<f", max(logodds)) + bytes([0xFF])
    for v in logodds:
        body += struct.pack("<f", v) + bytes([0])
    head = ("# Octomap OcTree file\nid OcTree\nsize %d\nres %s\ndata\n" % (16 + 8, res)).encode()
    return head + body


def octree():
    # Byte 0 of each input: bit 0 .ot, bit 1 octomap backend, bits 2-3 resolution index
    # (0.04, 0.02, 0.05, 0.1) -- see fuzz_octree_file.cpp.
    for r_i, res in enumerate(["0.04", "0.02", "0.05", "0.1"]):
        for backend in (0, 2):
            mode = backend | (r_i << 2)
            occ = [i % 3 == 0 for i in range(8)]
            put("octree_file", "bt_%s_%d" % (res, backend), bytes([mode]) + bt_file(res, occ))
            put("octree_file", "ot_%s_%d" % (res, backend),
                bytes([mode | 1]) + ot_file(res, [1.2, -0.8, 3.5, -2.0, 0.0, 0.4, -0.4, 2.0]))
    for f in sorted(glob.glob(os.path.join(ROOT, "tests", "fuzz", "data", "*.bt"))):
        put("octree_file", "map_" + os.path.basename(f), bytes([0]) + read(f))
        put("octree_file", "map_octomap_" + os.path.basename(f), bytes([2]) + read(f))


def points():
    # Byte 0 setup (resolution 0.04, no options); then scans: origin (3 coords of 3 bytes), count, points.
    def fixed(v):  # fixed point around the volume centre, see Reader::coord
        raw = max(-32768, min(32767, int(round(v * 16384))))
        return bytes([0]) + struct.pack(">h", raw)

    def special(k, raw=0):
        return bytes([0xE0 + k]) + struct.pack(">h", raw)

    def scan(origin, pts):
        return b"".join(origin) + bytes([len(pts)]) + b"".join(b"".join(p) for p in pts)

    o = [fixed(-0.1), fixed(0.0), fixed(0.05)]
    wall = [[fixed(0.1), fixed(y / 50.0), fixed(z / 50.0)] for y in range(-4, 5) for z in range(-4, 5)]
    put("map_points", "wall", bytes([0]) + scan(o, wall))
    put("map_points", "two_scans", bytes([0x21]) + scan(o, wall[:20]) + scan([fixed(0.1), fixed(0.1), fixed(0.1)], wall[20:40]))
    odd = [[special(0), fixed(0), fixed(0)], [special(2), fixed(0), fixed(0)], [special(4), special(5), fixed(0)],
           [fixed(1.9), fixed(-1.9), fixed(0)], [special(30), special(31), special(29)]]
    put("map_points", "specials", bytes([0x1c, 5, 3, 128 + 37]) + scan(o, odd + wall[:5]))
    put("map_points", "bad_origin", bytes([0]) + scan([special(2), fixed(0), fixed(0)], wall[:3]) + scan(o, wall[:3]))
    # Setup bit 7: a mode byte (bit 0 far_points drop, bit 1 discretize, bit 2 no-return rays after
    # each scan's points: a count, then the ends). A wall beyond the filter volume, no-return ends.
    far = [[fixed(1.5), fixed(y / 10.0), fixed(z / 10.0)] for y in range(-3, 4) for z in range(-3, 4)]
    nr = [[fixed(1.8), fixed(y / 5.0), fixed(0.3)] for y in range(-4, 5)]
    for mode in (0, 1, 2, 6, 7):
        put("map_points", "far_mode%d" % mode,
            bytes([0x80, mode]) + scan(o, wall[:10] + far) + (bytes([len(nr)]) + b"".join(b"".join(p) for p in nr) if mode & 4 else b""))


def report():
    run = os.path.join(ROOT, "tests", "browser", "fixture", "run")
    summary = read(os.path.join(run, "summary.json"))
    csv = read(os.path.join(run, "iterations.csv"))
    iters = [read(f) for f in sorted(glob.glob(os.path.join(run, "iterations", "iter_*.json")))]
    poses = b"iteration,x,y,z,qw,qx,qy,qz,score\n0,0.1,0.2,0.3,1,0,0,0,0.5\n"
    put("report", "fixture_run", SEP.join([summary, csv, poses] + iters))
    put("report", "fixture_summary_only", SEP.join([summary, csv, poses]))
    s = json.loads(summary)
    s.pop("initial_map_rle", None)
    put("report", "fixture_no_initial_map", SEP.join([json.dumps(s).encode(), csv, poses] + iters[:1]))


def robots():
    for f in sorted(glob.glob(os.path.join(ROOT, "robots", "*.yaml"))):
        put("robot_config", os.path.basename(f), read(f))


def checkpoint():
    # tests/fuzz/data: the checkpoint of `nbv explore --scene tests/data/scene_small.yaml --seed 3
    # --no-oracle` at map.resolution_m 0.1, camera 64 x 48, 4 candidates, 2 iterations (compact JSON).
    state = read(os.path.join(ROOT, "tests", "fuzz", "data", "checkpoint_state.json"))
    ot = read(os.path.join(ROOT, "tests", "fuzz", "data", "checkpoint_map_2.ot"))
    put("checkpoint", "run", state + SEP + ot)
    put("checkpoint", "no_map", state)
    put("checkpoint", "bt_as_map", state + SEP + read(os.path.join(ROOT, "tests", "fuzz", "data", "occluded_chair_seed2.bt")))
    # nbv-checkpoint/2 of the same run (checkpoint.full_every 10): state.json, then its chain.
    state2 = read(os.path.join(ROOT, "tests", "fuzz", "data", "checkpoint2_state.json"))
    chain = [read(os.path.join(ROOT, "tests", "fuzz", "data", "checkpoint2_%s.nbvc" % n))
             for n in ("full_0", "delta_1", "delta_2")]
    put("checkpoint", "chain", SEP.join([state2] + chain))
    put("checkpoint", "chain_no_files", state2)
    put("checkpoint", "chain_truncated_delta", SEP.join([state2, chain[0], chain[1][:len(chain[1]) // 2], chain[2]]))


def oracle_cache():
    # An oracle cache file of scene_small (10 poses) without its trailing SHA-256 (the harness adds it).
    put("oracle_cache", "scene_small", read(os.path.join(ROOT, "tests", "fuzz", "data", "oracle_cache.bin"))[:-32])


def dictionary(name, sources, extra):
    """A libFuzzer dictionary of the keys found in the seeds plus the format's syntax."""
    import re
    words = set(extra)
    for f in sources:
        text = read(f).decode("utf-8", "replace")
        words.update(m.group(1) for m in re.finditer(r"([A-Za-z_][A-Za-z0-9_]*)\"?\s*:", text))
    with open(os.path.join(ROOT, "tests", "fuzz", name), "w") as out:
        out.write("# Generated by make_corpus.py: keys of the seeds and syntax tokens.\n")
        for w in sorted(words):
            out.write('"%s"\n' % "".join(
                "\\" + c if c in '\\"' else c if 32 <= ord(c) < 127 else "\\x%02X" % ord(c) for c in w))


YAML_SYNTAX = [": ", "- ", "[", "]", "{", "}", ", ", "~", "null", "true", "false", "&a", "*a", "!!str", "<<",
               "|", ">", "---", "...", "#", "'", '"', "\n  ", ".nan", ".inf", "-.inf", "1e308", "-0", "0x7fffffff"]
JSON_SYNTAX = ["{", "}", "[", "]", ":", ",", "null", "true", "false", "1e308", "-1", "0", "\\u0000", "\n=====\n",
               "nbv-run/1"]


if __name__ == "__main__":
    for t in ("scene_yaml", "run_config", "ply", "octree_file", "map_points", "report", "robot_config", "checkpoint",
              "oracle_cache"):
        d = os.path.join(CORPUS, t)
        for f in glob.glob(os.path.join(d, "seed_*")):
            os.remove(f)
    scenes()
    configs()
    ply()
    octree()
    points()
    report()
    robots()
    checkpoint()
    oracle_cache()
    dictionary("yaml.dict", glob.glob(os.path.join(CORPUS, "scene_yaml", "seed_*")) +
               glob.glob(os.path.join(CORPUS, "run_config", "seed_*")), YAML_SYNTAX)
    dictionary("report.dict", glob.glob(os.path.join(CORPUS, "report", "seed_*")), JSON_SYNTAX)
    for t in sorted(os.listdir(CORPUS)):
        print(t, len(os.listdir(os.path.join(CORPUS, t))))
