#!/usr/bin/env bash
# The set-up guard's own test: scripts/check_setup.py must pass on setup.sh's list as it is, and
# fail, naming the package, on the list with one needed package taken out.
#   test_check_setup.sh BUILD_DIR PACKAGE...
# Each PACKAGE is one the build or its tests need and that no other listed package pulls in:
# a header package, a CMake config package (the fresh-machine failure of trajectory_msgs), a test's
# executable, a Python module of a test.
set -euo pipefail
build=$1
shift
here=$(cd "$(dirname "$0")/../.." && pwd)
guard=("$here/scripts/check_setup.py")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bash "$here/scripts/setup.sh" --list >"$tmp/full"

status=0
if ! /usr/bin/python3 "${guard[@]}" --packages "$tmp/full" "$build" >"$tmp/out_full" 2>&1; then
  echo "FAIL: the guard fails on setup.sh's own list:"; cat "$tmp/out_full"; status=1
fi
for pkg in "$@"; do
  grep -qx -- "$pkg" "$tmp/full" || { echo "FAIL: $pkg is not in setup.sh's list"; status=1; continue; }
  grep -vx -- "$pkg" "$tmp/full" >"$tmp/trimmed"
  rc=0
  /usr/bin/python3 "${guard[@]}" --packages "$tmp/trimmed" "$build" >"$tmp/out" 2>&1 || rc=$?
  if [[ $rc != 1 ]]; then
    echo "FAIL: without $pkg the guard exited $rc, not 1:"; cat "$tmp/out"; status=1
  elif ! grep -q "belongs to package $pkg, which is neither in" "$tmp/out"; then
    echo "FAIL: without $pkg the guard failed but did not name it:"; cat "$tmp/out"; status=1
  else
    echo "ok: without $pkg: $(grep -m1 "package $pkg," "$tmp/out")"
  fi
done
exit $status
