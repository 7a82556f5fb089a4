#!/usr/bin/env python3
"""Are two runs the same run? `same_runs.py [--ignore KEY]... A B` compares two run directories, or
two trees of run directories matched by their relative paths (every directory holding a summary.json).

The same run means: poses.csv and final.bt byte for byte, and summary.json, iterations.csv and every
iterations/iter_NNN.json equal once the wall-clock fields are set aside (keys ending in _ms or
_time_s, and the summary's per_iteration timings). --ignore KEY also sets aside a summary.json key
whose meaning a documented format change altered (e.g. world_sha256 after a robot file gained a
section); --new-config-keys sets aside config keys (summary.json's "config") that only one side
has, as a newer binary that declared new keys writes them, while every key both have must still be
equal; the views, poses and maps are never ignored. Prints SAME RUN or DIFFERENT with the first
difference per pair; exits 1 when any pair differs or a run is missing from either side.
"""
import csv
import json
import os
import sys

TIMING_SUFFIXES = ('_ms', '_time_s')


def strip(value):
    """The value without its wall-clock fields."""
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if not k.endswith(TIMING_SUFFIXES)}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def first_difference(a, b, at=''):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f'{at}.{k} only on one side'
            d = first_difference(a[k], b[k], f'{at}.{k}')
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f'{at}: {len(a)} vs {len(b)} items'
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f'{at}[{i}]')
            if d:
                return d
        return None
    return None if a == b else f'{at}: {json.dumps(a)[:80]} vs {json.dumps(b)[:80]}'


def csv_rows(path):
    with open(path, newline='') as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in r.items() if not k.endswith(TIMING_SUFFIXES)} for r in rows]


IGNORED = set()
NEW_CONFIG_KEYS = [False]


def common_keys(a, b):
    """a and b with the dict keys only one of them has removed, recursively."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = set(a) & set(b)
        pairs = {k: common_keys(a[k], b[k]) for k in keys}
        return {k: p[0] for k, p in pairs.items()}, {k: p[1] for k, p in pairs.items()}
    return a, b


def summary(path):
    s = strip(json.load(open(path)))
    return {k: v for k, v in s.items() if k not in IGNORED}


def compare_run(a, b):
    """None when a and b are the same run, else the first difference."""
    for name in ('poses.csv', 'final.bt'):
        pa, pb = os.path.join(a, name), os.path.join(b, name)
        if os.path.exists(pa) != os.path.exists(pb):
            return f'{name} only on one side'
        if os.path.exists(pa) and open(pa, 'rb').read() != open(pb, 'rb').read():
            return f'{name} differs'
    sa, sb = summary(os.path.join(a, 'summary.json')), summary(os.path.join(b, 'summary.json'))
    if NEW_CONFIG_KEYS[0] and 'config' in sa and 'config' in sb:
        sa['config'], sb['config'] = common_keys(sa['config'], sb['config'])
    d = first_difference(sa, sb, 'summary.json')
    if d:
        return d
    ca, cb = os.path.join(a, 'iterations.csv'), os.path.join(b, 'iterations.csv')
    if os.path.exists(ca) or os.path.exists(cb):
        if not (os.path.exists(ca) and os.path.exists(cb)):
            return 'iterations.csv only on one side'
        d = first_difference(csv_rows(ca), csv_rows(cb), 'iterations.csv')
        if d:
            return d
    ia, ib = os.path.join(a, 'iterations'), os.path.join(b, 'iterations')
    fa = sorted(os.listdir(ia)) if os.path.isdir(ia) else []
    fb = sorted(os.listdir(ib)) if os.path.isdir(ib) else []
    if fa != fb:
        return f'iterations/: {len(fa)} vs {len(fb)} files'
    for f in fa:
        d = first_difference(strip(json.load(open(os.path.join(ia, f)))), strip(json.load(open(os.path.join(ib, f)))),
                             f'iterations/{f}')
        if d:
            return d
    return None


def run_dirs(root):
    if os.path.exists(os.path.join(root, 'summary.json')):
        return ['.']
    found = []
    for d, dirs, files in os.walk(root):
        dirs.sort()
        if 'summary.json' in files and 'checkpoint' not in d.split(os.sep):
            found.append(os.path.relpath(d, root))
            dirs[:] = []
    return found


def main(argv):
    while len(argv) > 1 and argv[1] in ('--ignore', '--new-config-keys'):
        if argv[1] == '--new-config-keys':
            NEW_CONFIG_KEYS[0] = True
            argv = argv[:1] + argv[2:]
            continue
        if len(argv) < 3:
            break
        IGNORED.add(argv[2])
        argv = argv[:1] + argv[3:]
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    a, b = argv[1], argv[2]
    ra, rb = set(run_dirs(a)), set(run_dirs(b))
    if not ra and not rb:
        print(f'no run directory under {a} or {b}', file=sys.stderr)
        return 2
    bad = 0
    for rel in sorted(ra | rb):
        if rel not in ra or rel not in rb:
            print(f'{rel}: MISSING on the {"first" if rel not in ra else "second"} side')
            bad += 1
            continue
        d = compare_run(os.path.join(a, rel), os.path.join(b, rel))
        print(f'{rel}: ' + ('SAME RUN' if d is None else f'DIFFERENT ({d})'))
        bad += d is not None
    print(f'{len(ra | rb) - bad} of {len(ra | rb)} the same run')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
