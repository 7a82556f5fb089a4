#!/usr/bin/env bash
# `nbv compare` on a real one-node Slurm cluster (issue 27 item 6): this script starts munged,
# slurmctld and slurmd on 127.0.0.1 with a generated slurm.conf (its own key, socket, ports, state
# and spool directories under a temporary directory), submits a tiny grid with
# `--emit slurm` + sbatch, collects it, and checks that its results.csv equals a local `--jobs 2`
# run of the same grid, timings aside. Every daemon it started is stopped on exit, pass or fail.
#   test_slurm_grid.sh NBV_BINARY SOURCE_DIR
# Exit 77 (ctest: skipped) when not root: the daemons need it. Missing Slurm or munge programs
# fail: scripts/setup.sh installs them.
set -euo pipefail
NBV=$1
SRC=$2
BOUND_S=${NBV_SLURM_WAIT_S:-150}  # the grid's wait on the cluster; ctest's TIMEOUT is above it

if [ "$(id -u)" -ne 0 ]; then
  echo "SKIPPED: the Slurm test starts munged, slurmctld and slurmd as root; run ctest as root (CI does)"
  exit 77
fi
for p in munged slurmctld slurmd sbatch squeue sinfo scancel python3; do
  command -v "$p" >/dev/null || { echo "FAIL: $p not found (bash scripts/setup.sh installs slurm-wlm and munge)"; exit 1; }
done

T=$(mktemp -d /tmp/nbv_slurm_test.XXXXXX)
PIDS=()
cleanup() {
  local rc=$?
  # Jobs first, so no slurmstepd outlives its slurmd; then the daemons, by the ids this script has.
  if [ ${#PIDS[@]} -ge 2 ]; then
    scancel --quiet --user=root 2>/dev/null || true
    for _ in $(seq 1 20); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do kill "${PIDS[i]}" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 1 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ $rc -ne 0 ]; then
    echo "---- daemon logs ($T/log)"
    tail -n 20 "$T"/log/* 2>/dev/null || true
    tail -n 20 "$T"/slurm_grid/slurm/*.out 2>/dev/null || true
  fi
  rm -rf "$T"
  exit $rc
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# munge: its own key (readable only by root) and socket; Slurm reaches it through AuthInfo.
mkdir -p "$T/munge_key" "$T/munge_run" "$T/state" "$T/spool" "$T/log"
chmod 700 "$T/munge_key"
chmod 755 "$T" "$T/munge_run"
dd if=/dev/urandom of="$T/munge_key/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge_key/munge.key"
munged --foreground --force --socket="$T/munge_run/munge.socket" --key-file="$T/munge_key/munge.key" \
  --pid-file="$T/munge_run/munged.pid" --log-file="$T/log/munged.log" --seed-file="$T/munge_key/munged.seed" \
  > "$T/log/munged.out" 2>&1 &
PIDS+=($!)

# Two free ports on 127.0.0.1, not Slurm's defaults (6817, 6818): another cluster may be running.
read -r CTLD_PORT SLURMD_PORT < <(python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in socks])')
HOST=$(hostname -s)
cat > "$T/slurm.conf" <<CONF
ClusterName=nbvtest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge_run/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ReturnToService=2
NodeName=nbvnode NodeHostname=$HOST NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=nbv Nodes=nbvnode Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$T/slurm.conf
for _ in $(seq 1 20); do [ -S "$T/munge_run/munge.socket" ] && break; sleep 0.25; done
slurmctld -D -f "$SLURM_CONF" > "$T/log/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N nbvnode > "$T/log/slurmd.out" 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 1 60); do
  state=$(sinfo -h -N -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || { echo "FAIL: the node did not come up idle (sinfo: '$state')"; exit 1; }
echo "cluster up: slurmctld :$CTLD_PORT, slurmd :$SLURMD_PORT, node nbvnode $(sinfo -h -N -o %c) CPUs"

# The grid: two scenes (the small one and a copy with the box moved) x two strategies x one seed.
sed 's/position: \[1.05, -0.12, 0.54\]/position: [1.10, 0.05, 0.54]/' "$SRC/tests/data/scene_small.yaml" \
  > "$T/scene_moved.yaml"
if cmp -s "$SRC/tests/data/scene_small.yaml" "$T/scene_moved.yaml"; then echo "FAIL: the box was not moved"; exit 1; fi
export NBV_DATA_DIR=$SRC NBV_CACHE_DIR=$T/oracle_cache
grid() { "$NBV" compare --scenes "$SRC/tests/data/scene_small.yaml,$T/scene_moved.yaml" --strategies default,random \
  --seeds 1 --config "$SRC/tests/data/config_fast.yaml" "$@"; }

grid --emit slurm --out "$T/slurm_grid"
SCRIPT=$T/slurm_grid/slurm/compare.sbatch
grep -q -- '--array=0-3$' "$SCRIPT" || { echo "FAIL: not an array over cells 0-3:"; cat "$SCRIPT"; exit 1; }
# Before any cell ran, collect lists all four as missing and says so with its exit code.
if "$NBV" compare --collect "$T/slurm_grid" > "$T/collect0.txt" 2>&1; then
  echo "FAIL: --collect of an unrun grid exited 0"; cat "$T/collect0.txt"; exit 1
fi
[ "$(grep -c '^missing: cell' "$T/collect0.txt")" -eq 4 ] || { echo "FAIL: 4 missing cells expected:"; cat "$T/collect0.txt"; exit 1; }

start=$(date +%s)
timeout "$BOUND_S" sbatch --wait --quiet "$SCRIPT" || {
  echo "FAIL: the job array did not finish within $BOUND_S s (or a task failed)"; squeue; exit 1; }
echo "job array done in $(($(date +%s) - start)) s"
"$NBV" compare --collect "$T/slurm_grid" || { echo "FAIL: --collect after the job array (above: the missing cells)"; exit 1; }
for k in 0 1 2 3; do grep -q "^cell $k of 4, " "$T/slurm_grid/slurm/cell_$k.out" || {
  echo "FAIL: cell $k's output:"; cat "$T/slurm_grid/slurm/cell_$k.out"; exit 1; }; done

grid --jobs 2 --out "$T/local_grid"
# results.csv without its timing columns (compare::csvTimingColumns in libs/compare/src/results.cpp).
strip() { python3 -c '
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
drop = {i for i, c in enumerate(rows[0]) if c in ("compute_s_per_iteration", "wall_s", "think_s")}
for r in rows:
    print(",".join(c for i, c in enumerate(r) if i not in drop))' "$1"; }
if ! diff <(strip "$T/local_grid/results.csv") <(strip "$T/slurm_grid/results.csv"); then
  echo "FAIL: the Slurm grid's results.csv differs from the local grid's (above: < local, > slurm)"
  exit 1
fi
[ "$(grep -c ',ok,' "$T/slurm_grid/results.csv")" -eq 4 ] || { echo "FAIL: not 4 ok rows"; cat "$T/slurm_grid/results.csv"; exit 1; }
echo "PASS: the Slurm grid's results.csv equals the local --jobs 2 grid's (timings aside)"
