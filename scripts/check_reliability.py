#!/usr/bin/env python3
"""Checks that every row of docs/RELIABILITY.md's fault table cites a test that exists.

A citation is a backticked name in the row's last column: a gtest case (`Suite.Name`), a suite
(`Suite.*`) or a ctest name (`setup_guard_names_a_missing_package`). Each is looked up in the
tests `ctest -N` lists in BUILD_DIR (gtest_discover_tests registers every case by name). A row
fails when a cited Suite.Name is unknown, or when none of its citations is a known test.

A gtest binary that was not built shows in `ctest -N` as `<binary>_NOT_BUILT`; its cases are
unknown then, so an unknown citation is reported together with the unbuilt binaries.

Usage: check_reliability.py [--doc docs/RELIABILITY.md] BUILD_DIR
Exit 0 when every row cites an existing test, 1 otherwise (each problem on its own line).
"""
import argparse
import fnmatch
import re
import subprocess
import sys
from pathlib import Path

GTEST_NAME = re.compile(r"^[A-Z][A-Za-z0-9_]*\.(\*|[A-Za-z0-9_]+\*?)$")
CTEST_NAME = re.compile(r"^[a-z][a-z0-9_]+$")


def ctest_names(build_dir):
    out = subprocess.run(["ctest", "-N"], cwd=build_dir, capture_output=True, text=True, check=True).stdout
    return [m.group(1) for m in re.finditer(r"^\s*Test\s+#\d+:\s+(\S+)\s*$", out, re.M)]


def fault_table_rows(doc):
    """The rows (line number, cells) of the first table whose header's last column is 'test'."""
    rows, in_table = [], False
    for n, line in enumerate(doc.read_text().splitlines(), 1):
        if not line.startswith("|"):
            if in_table:
                break
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not in_table:
            in_table = cells[-1].lower() == "test"
            continue
        if set(line.replace("|", "").strip()) <= set("-: "):
            continue
        rows.append((n, cells))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build_dir")
    ap.add_argument("--doc", default=str(Path(__file__).resolve().parent.parent / "docs" / "RELIABILITY.md"))
    args = ap.parse_args()
    # A parameterised case is registered as Prefix/Suite.Name/Param: cited as Suite.Name.
    names = sorted({re.sub(r"^[^./]+/|/[^/]+$", "", n) for n in ctest_names(args.build_dir)})
    known = set(names)
    unbuilt = sorted(n[: -len("_NOT_BUILT")] for n in names if n.endswith("_NOT_BUILT"))
    rows = fault_table_rows(Path(args.doc))
    if not rows:
        print(f"{args.doc}: no fault table (a table whose last column is 'test')")
        return 1
    problems = []
    for line, cells in rows:
        cited = re.findall(r"`([^`]+)`", cells[-1])
        found = 0
        for c in cited:
            if GTEST_NAME.match(c):
                hits = fnmatch.filter(names, c) if "*" in c else ([c] if c in known else [])
                if hits:
                    found += 1
                else:
                    hint = f" (not built: {', '.join(unbuilt)})" if unbuilt else ""
                    problems.append(f"{args.doc}:{line}: `{c}` is not a test ctest knows{hint}")
            elif CTEST_NAME.match(c) and c in known:
                found += 1
        if found == 0:
            problems.append(f"{args.doc}:{line}: the row '{cells[0]}' cites no existing test")
    for p in problems:
        print(p)
    print(f"{len(rows)} rows, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
