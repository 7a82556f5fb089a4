"""A ranking for the comparison test: `uv` evaluated from Python with the config in
$NBV_TEST_UV_CONFIG (the uv strategy's, as `nbv compare` wrote it)."""
import os

import nbv


def uv(m, candidates):
    return nbv.evaluate(m, candidates["poses"], config=os.environ["NBV_TEST_UV_CONFIG"])["metric"]
