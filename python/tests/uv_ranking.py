"""A ranking for the comparison test: `uv` evaluated from Python with the config in
$NBV_TEST_UV_CONFIG (the uv strategy's, as `nbv compare` wrote it); each call appends a line to
$NBV_TEST_CALLS when set, so the test sees that Python ranked."""
import os

import nbv


def uv(m, candidates):
    if os.environ.get("NBV_TEST_CALLS"):
        with open(os.environ["NBV_TEST_CALLS"], "a") as f:
            f.write(f"{len(candidates['poses'])}\n")
    return nbv.evaluate(m, candidates["poses"], config=os.environ["NBV_TEST_UV_CONFIG"])["metric"]
