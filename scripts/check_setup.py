#!/usr/bin/python3
"""The set-up guard: proves that scripts/setup.sh's package list is complete for a build and its tests.

    scripts/check_setup.py [--packages FILE] BUILD_DIR [BUILD_DIR...]

It collects every file from outside the source tree that a configured and built BUILD_DIR read or
that its tests need at run time:
  - the headers in the compilers' dependency records (`ninja -t deps`);
  - every absolute path ninja's build graph names (libraries linked, files custom commands read,
    such as genmsg's .msg definitions) (`ninja -t inputs`);
  - the CMake files configure read: CMake's file API `cmakeFiles` reply (package config files,
    catkin's included config files, find modules), the config file of every `*_DIR` entry and every
    FILEPATH entry (compilers, find_program and find_library results) of CMakeCache.txt;
  - the run-time needs of the tests, from ctest's own list of test commands (`ctest
    --show-only=json-v1`): the executables they run, the programs the scripts they run call (shell
    command words; the argv lists of Python's subprocess calls), and the modules the Python tests
    import, resolved by the Python interpreter that runs them with the test's PYTHONPATH.

For each file it finds the Debian package that owns it (dpkg's file database, what `dpkg -S`
reads). That package must be in setup.sh's list (`bash scripts/setup.sh --list`, or --packages FILE)
or in the list's dependency closure (`apt-cache depends --recurse --no-recommends --no-suggests`),
or be Essential (on every Debian system). Each miss is a line naming the file, who needs it, and the
package to add; the exit status is then 1. Files no package owns are listed with where they come
from (the npm registry's node_modules, a toolchain outside dpkg) and are not failures.

The list in setup.sh stays the one place that names packages: this guard reads it and names none.
"""
import argparse
import ast
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(argv, **kw):
    return subprocess.run(argv, capture_output=True, text=True, **kw)


# ---------------------------------------------------------------------------------------- packages

def setup_list(packages_file):
    if packages_file:
        text = Path(packages_file).read_text()
    else:
        r = run(["bash", str(ROOT / "scripts/setup.sh"), "--list"])
        if r.returncode != 0:
            sys.exit("check_setup: `bash scripts/setup.sh --list` failed: " + r.stderr.strip())
        text = r.stdout
    return [p for p in text.split() if p]


def closure(packages):
    """Every package reachable from `packages` through Depends/PreDepends (all alternatives, every
    provider of a virtual package), as apt resolves an install of the list."""
    r = run(["apt-cache", "depends", "--recurse", "--no-recommends", "--no-suggests", "--no-conflicts",
             "--no-breaks", "--no-replaces", "--no-enhances"] + packages)
    if r.returncode != 0:
        sys.exit("check_setup: apt-cache depends failed (run `apt-get update` once): " + r.stderr.strip())
    names = set(packages)
    for line in r.stdout.splitlines():
        if not line.startswith(" "):
            names.add(line.strip().strip("<>"))
        else:
            m = re.match(r"\s*\|?(?:Pre)?Depends:\s*<?([^>\s]+)>?", line)
            names.add((m.group(1) if m else line.strip()).strip("<>"))
    return {n.split(":")[0] for n in names}


def essential_packages():
    r = run(["dpkg-query", "-W", "-f=${Package} ${Essential}\n"])
    return {l.split()[0] for l in r.stdout.splitlines() if l.endswith(" yes")}


class FileOwners:
    """dpkg's file database (/var/lib/dpkg/info/*.list, what dpkg -S searches), by path."""

    def __init__(self):
        self.owner = {}
        for lst in Path("/var/lib/dpkg/info").glob("*.list"):
            pkg = lst.stem.split(":")[0]
            for line in lst.read_text(errors="replace").splitlines():
                self.owner.setdefault(line, pkg)

    def find(self, path):
        """The owning package of `path`, trying the path as given, its real path and the /usr-merged
        twins (/lib <-> /usr/lib, /bin <-> /usr/bin), as dpkg records either."""
        candidates = [path, os.path.realpath(path)]
        for p in list(candidates):
            for a, b in (("/usr/lib/", "/lib/"), ("/usr/bin/", "/bin/"), ("/usr/sbin/", "/sbin/")):
                if p.startswith(a):
                    candidates.append(b + p[len(a):])
                elif p.startswith(b):
                    candidates.append(a + p[len(b):])
        for c in candidates:
            c = os.path.normpath(c)
            if c in self.owner:
                return self.owner[c]
        return None


# ----------------------------------------------------------------------------------- what was read

class Needs:
    def __init__(self, trees):
        self.trees = [str(t.resolve()) for t in trees]
        self.files = {}  # path -> first reason

    def add(self, path, why):
        if not path or not path.startswith("/"):
            return
        path = os.path.normpath(path)
        real = os.path.realpath(path)
        if any(real == t or real.startswith(t + "/") or path.startswith(t + "/") for t in self.trees):
            return
        if not os.path.exists(path):
            return
        self.files.setdefault(path, why)


def ninja_files(build, needs):
    r = run(["ninja", "-C", str(build), "-t", "deps"])
    if r.returncode != 0:
        sys.exit(f"check_setup: ninja -t deps in {build} failed: {r.stderr.strip()}")
    target = None
    for line in r.stdout.splitlines():
        if line and not line.startswith(" "):
            target = line.split(":")[0]
        elif line.strip():
            needs.add(line.strip(), f"compiling {target} ({build.name})")
    r = run(["ninja", "-C", str(build), "-t", "inputs", "all"])
    for line in r.stdout.splitlines():
        needs.add(line.strip(), f"ninja's build graph ({build.name}/build.ninja)")


def cmake_files(build, needs):
    reply = build / ".cmake/api/v1/reply"
    indexes = sorted(reply.glob("index-*.json")) if reply.is_dir() else []
    found = False
    if indexes:
        index = json.loads(indexes[-1].read_text())
        for obj in index.get("objects", []):
            if obj.get("kind") == "cmakeFiles":
                data = json.loads((reply / obj["jsonFile"]).read_text())
                top = data["paths"]["source"]
                for inp in data.get("inputs", []):
                    p = inp["path"]
                    p = p if os.path.isabs(p) else os.path.join(top, p)
                    needs.add(p, f"read by CMake's configure ({build.name})")
                found = True
    if not found:
        sys.exit(f"check_setup: {build} has no CMake file-API cmakeFiles reply: configure it with "
                 "scripts/build.sh (which asks for it) or touch "
                 f"{build}/.cmake/api/v1/query/cmakeFiles-v1 and re-run cmake")
    # A FILEPATH entry is a need when the generated build or the tests run it: CMake's toolchain
    # probing also records tools it found and the build never calls (a linker the compiler driver
    # does not use, addr2line, the IPO archiver), which a machine without them does not miss.
    generated = "\n".join(p.read_text(errors="replace") for p in
                          [build / "build.ninja", build / "CMakeFiles" / "rules.ninja", *build.rglob("CTestTestfile.cmake")]
                          if p.is_file())
    cache = build / "CMakeCache.txt"
    for line in cache.read_text().splitlines():
        m = re.match(r"([A-Za-z0-9_.+-]+):(PATH|FILEPATH)=(.*)$", line)
        if not m or not m.group(3).startswith("/"):
            continue
        key, kind, value = m.groups()
        if kind == "FILEPATH":
            if value in generated:
                needs.add(value, f"CMakeCache.txt {key} ({build.name})")
        elif key.endswith("_DIR") and os.path.isdir(value):
            stem = key[:-4]
            for name in (f"{stem}Config.cmake", f"{stem.lower()}-config.cmake"):
                needs.add(os.path.join(value, name), f"CMakeCache.txt {key} ({build.name})")


# ---------------------------------------------------------------------------- what the tests run

SKIP_WORDS = {"env", "exec", "nice", "time", "command", "sudo", "timeout", "then", "do", "else", "if",
              "while", "until", "!", "elif", "xargs"}


def shell_commands(text):
    """Command words of a shell script or `sh -c` string: the first word of each simple command."""
    words = set()
    functions = set(re.findall(r"^\s*(?:function\s+)?([A-Za-z_][\w-]*)\s*\(\)", text, re.M))
    for raw in text.splitlines():
        line = raw.split(" #")[0] if not raw.lstrip().startswith("#") else ""
        for part in re.split(r"\|\||&&|[;|&`]|\$\(|\(\s*|\{\s|\bthen\b|\bdo\b|\belse\b", line):
            try:
                toks = shlex.split(part, comments=True)
            except ValueError:
                toks = part.split()
            i = 0
            while i < len(toks):
                t = toks[i]
                if re.match(r"^[A-Za-z_]\w*=", t) or t in SKIP_WORDS or t.startswith("-") or t.isdigit():
                    i += 1
                    continue
                break
            if i < len(toks):
                w = toks[i]
                if re.match(r"^[A-Za-z0-9_.+/-]+$", w) and w not in functions and "$" not in w:
                    words.add(w)
    return words


def python_file_needs(path, seen, commands, modules):
    """Literal argv[0]s of calls made with a list display, and imports, of a Python test file and of
    the local modules it imports."""
    path = Path(path)
    if path in seen or not path.is_file():
        return
    seen.add(path)
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and node.args and isinstance(node.args[0], (ast.List, ast.Tuple)):
            elts = node.args[0].elts
            if elts and isinstance(elts[0], ast.Constant) and isinstance(elts[0].value, str):
                commands.add((elts[0].value, str(path)))
        elif isinstance(node, ast.Import):
            for a in node.names:
                modules.add((a.name.split(".")[0], str(path)))
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            modules.add((node.module.split(".")[0], str(path)))
    for mod, _ in list(modules):
        local = path.parent / f"{mod}.py"
        if local.is_file():
            python_file_needs(local, seen, commands, modules)


def resolve_command(word, env_path):
    if "/" in word:
        return word if os.path.isabs(word) else None
    kind = run(["bash", "-c", f"type -t {shlex.quote(word)}"]).stdout.strip()
    if kind in ("builtin", "keyword", "function", "alias"):
        return None
    return shutil.which(word, path=env_path)


def test_needs(build, needs, unowned):
    r = run(["ctest", "--show-only=json-v1"], cwd=str(build))
    if r.returncode != 0:
        sys.exit(f"check_setup: ctest --show-only in {build} failed: {r.stderr.strip()}")
    tests = json.loads(r.stdout).get("tests", [])
    for t in tests:
        name, argv = t["name"], list(t.get("command") or [])
        env = {}
        for prop in t.get("properties", []):
            if prop["name"] == "ENVIRONMENT":
                env.update(v.split("=", 1) for v in prop["value"] if "=" in v)
        path_env = env.get("PATH", os.environ.get("PATH", ""))
        why = f"test {name}"
        # cmake -E env VAR=... prog args: the program after the assignments.
        while len(argv) > 3 and argv[1:3] == ["-E", "env"]:
            needs.add(argv[0], why)
            argv = argv[3:]
            while argv and re.match(r"^[A-Za-z_]\w*=", argv[0]):
                argv.pop(0)
        if not argv:
            continue
        exe = resolve_command(argv[0], path_env) or argv[0]
        needs.add(exe, why)
        scripts = []
        if os.path.basename(exe) in ("sh", "bash") and "-c" in argv:
            text = argv[argv.index("-c") + 1]
            for w in shell_commands(text):
                needs.add(resolve_command(w, path_env) or "", f"{why} (sh -c)")
        for a in argv[1:]:
            if a.endswith((".sh", ".py", ".mjs")) and os.path.isfile(a):
                scripts.append(a)
        if exe.endswith(".sh") and os.path.isfile(exe):
            scripts.append(exe)
        for s in scripts:
            if s.endswith(".sh"):
                for w in shell_commands(Path(s).read_text()):
                    needs.add(resolve_command(w, path_env) or "", f"{why} ({os.path.basename(s)})")
            elif s.endswith(".py"):
                commands, modules = set(), set()
                python_file_needs(s, set(), commands, modules)
                for w, src in commands:
                    needs.add(resolve_command(w, path_env) or "", f"{why} ({os.path.basename(src)})")
                python_modules(exe, env, modules, needs, why, os.path.dirname(os.path.abspath(s)))
            elif s.endswith(".mjs"):
                for mod in node_modules(Path(s), set()):
                    unowned.setdefault(f"npm module {mod}", f"{why}: from the npm registry "
                                       "(report/package.json, installed by the build)")


def node_modules(path, seen):
    """The npm packages a Node.js test script and the local modules it imports load (node:
    built-ins aside)."""
    if path in seen or not path.is_file():
        return set()
    seen.add(path)
    found = set()
    for m in re.findall(r"""from\s+['"]([^'"]+)['"]|require\(\s*['"]([^'"]+)['"]""", path.read_text()):
        mod = m[0] or m[1]
        if mod.startswith("."):
            found |= node_modules((path.parent / mod).resolve(), seen)
        elif not mod.startswith("node:"):
            found.add(mod)
    return found


def python_modules(python, env, modules, needs, why, script_dir):
    """Where the interpreter that runs a test finds each module it imports (stdlib included: a
    Debian python3-* or libpython3 package owns it), searching first the script's own directory,
    as the interpreter does for a script."""
    names = sorted({m for m, _ in modules})
    code = ("import importlib.util,json,sys\nout={}\nfor n in sys.argv[1:]:\n"
            "  try:\n    s=importlib.util.find_spec(n)\n  except Exception:\n    s=None\n"
            "  out[n]=None if s is None else (s.origin or (list(s.submodule_search_locations or [None])[0]))\n"
            "print(json.dumps(out))")
    run_env = dict(os.environ)
    run_env.update(env)
    run_env["PYTHONPATH"] = os.pathsep.join(p for p in (script_dir, run_env.get("PYTHONPATH", "")) if p)
    r = run([python, "-c", code] + names, env=run_env)
    if r.returncode != 0:
        sys.exit(f"check_setup: could not ask {python} for the modules of {why}: {r.stderr.strip()}")
    for mod, origin in json.loads(r.stdout).items():
        src = ", ".join(sorted({s for m, s in modules if m == mod}))
        if origin is None:
            needs.missing_modules = getattr(needs, "missing_modules", [])
            needs.missing_modules.append(f"python module {mod} (imported by {src}) is not found by {python}")
        elif origin not in ("built-in", "frozen"):
            needs.add(origin, f"{why}: python module {mod}")


# ---------------------------------------------------------------------------------------- verdict

def where_from(path):
    if "/node_modules/" in path:
        return "the npm registry (node_modules)"
    if path.startswith(str(Path.home())) or "/.pyenv/" in path:
        return "the machine image's own toolchain (outside dpkg)"
    if path.startswith("/usr/local/"):
        return "installed by hand or by the image under /usr/local (outside dpkg)"
    return "no Debian package"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("builds", nargs="+", type=Path)
    ap.add_argument("--packages", help="a file with the package list to check instead of setup.sh's")
    ap.add_argument("--no-tests", action="store_true", help="skip the tests' run-time needs")
    ap.add_argument("--verbose", action="store_true", help="print every file with its package")
    args = ap.parse_args()

    listed = setup_list(args.packages)
    allowed = closure(listed) | essential_packages()
    owners = FileOwners()
    unowned = {}
    missing = {}
    n_files = 0
    problems = []
    for build in args.builds:
        build = build.resolve()
        if not (build / "build.ninja").is_file():
            sys.exit(f"check_setup: {build} is not a configured Ninja build directory")
        needs = Needs([ROOT, build])
        ninja_files(build, needs)
        cmake_files(build, needs)
        if not args.no_tests:
            test_needs(build, needs, unowned)
        problems += getattr(needs, "missing_modules", [])
        n_files += len(needs.files)
        for path, why in sorted(needs.files.items()):
            pkg = owners.find(path)
            if pkg is None:
                unowned.setdefault(path, f"{why}: {where_from(path)}")
                continue
            if args.verbose:
                print(f"  {pkg:40s} {path}")
            if pkg not in allowed:
                missing.setdefault(pkg, []).append((path, why))

    for what, src in sorted(unowned.items()):
        print(f"check_setup: not from a Debian package: {what} ({src})")
    for p in problems:
        print(f"check_setup: MISSING: {p}")
    for pkg, files in sorted(missing.items()):
        path, why = files[0]
        more = f" and {len(files) - 1} more file(s)" if len(files) > 1 else ""
        print(f"check_setup: MISSING: {path}{more} ({why}) belongs to package {pkg}, which is neither in "
              f"scripts/setup.sh's list nor in its dependency closure: add {pkg} to PACKAGES in scripts/setup.sh")
    builds = ", ".join(b.name for b in args.builds)
    if missing or problems:
        print(f"check_setup: FAILED: {len(missing)} package(s) missing from the set-up list "
              f"({n_files} files checked in {builds})")
        return 1
    print(f"check_setup: ok: {n_files} files from outside the tree ({builds}) belong to {len(listed)} listed "
          f"packages or their dependency closure ({len(allowed)} packages); {len(unowned)} not from Debian packages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
