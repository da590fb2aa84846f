#!/usr/bin/env bash
# make test-slurm: a one-node Slurm cluster on this machine runs a small
# directional analysis of chapter 4 (tests/pipelines/tiny.mk: sample,
# triaxial, stabilized states, and the probes and envelopes when probe/w2env
# are in the tree) through `srun`, and every result file must equal the local
# run's (all datasets and attributes except /provenance, which records the
# paths and the time, and a root `source` path attribute). Needs root on
# Debian 12; installs slurmctld, slurmd, slurm-client and munge when missing. The daemons run from a scratch
# directory with a generated munge key and are stopped at the end (by the
# process ids this script started).
#
# Slurm settings for a container without systemd or cgroups (Slurm 22.05):
# ProctrackType=proctrack/linuxproc, TaskPlugin=task/none,
# SelectType=select/cons_tres, state and spool directories in the scratch
# folder, SlurmUser=root.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD

pkgs="slurmctld slurmd slurm-client munge"
missing=$(for p in $pkgs; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || echo "$p"; done)
if [ -n "$missing" ]; then
  echo "installing Debian packages:" $missing
  SUDO=$([ "$(id -u)" = 0 ] || echo sudo)
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing
fi
[ "$(id -u)" = 0 ] || { echo "error: test-slurm starts slurmd as root (run it as root)" >&2; exit 1; }

S=$(mktemp -d /tmp/lab-slurm.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done; kill -9 "$p" 2>/dev/null || true; done
  if [ "${KEEP_SLURM_DIR:-0}" = 1 ]; then echo "scratch kept in $S"; else rm -rf "$S"; fi
}
trap cleanup EXIT
mkdir -p "$S/state" "$S/spool" "$S/munge"
chmod 700 "$S/munge"

# munge with a generated key and its own socket
dd if=/dev/urandom of="$S/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$S/munge/munge.key"
munged --foreground --force --key-file="$S/munge/munge.key" --socket="$S/munge/socket" \
  --pid-file="$S/munge/munged.pid" --log-file="$S/munge/munged.log" --seed-file="$S/munge/seed" > "$S/munge/out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$S/munge/socket" ] && break; sleep 0.1; done
[ -S "$S/munge/socket" ] || { cat "$S/munge/munged.log" >&2; echo "error: munged did not start" >&2; exit 1; }

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {printf "%d", $2/1024/2}' /proc/meminfo)
cat > "$S/slurm.conf" <<EOF
ClusterName=labtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$S/munge/socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/slurmctld.log
SlurmdLogFile=$S/slurmd.log
ReturnToService=2
NodeName=labnode NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=lab Nodes=labnode Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$S/slurm.conf
slurmctld -D -i > "$S/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N labnode > "$S/slurmd.out" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 120); do
  if sinfo -h -N -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then up=1; break; fi
  sleep 0.5
done
if [ $up = 0 ]; then
  tail -20 "$S/slurmctld.log" "$S/slurmd.log" >&2 || true
  echo "error: the one-node cluster did not come up" >&2; exit 1
fi
sinfo
srun -n1 hostname >/dev/null || { tail -20 "$S/slurmd.log" >&2; echo "error: srun hostname failed" >&2; exit 1; }

M=(make --no-print-directory chapter4 SCALE=tiny SCALE_FILE=tests/pipelines/tiny.mk THREADS=1)
start=$(date +%s)
"${M[@]}" -j2 OUT_ROOT="$S/local" > "$S/local.log" 2>&1 || { cat "$S/local.log"; echo "error: local run failed" >&2; exit 1; }
"${M[@]}" -j"$cpus" OUT_ROOT="$S/slurm" RUN='srun -n1 -c1 --quiet' > "$S/slurm.log" 2>&1 \
  || { cat "$S/slurm.log"; echo "error: run through srun failed" >&2; exit 1; }
n=$(grep -c '^srun -n1 -c1 --quiet bin/' "$S/slurm.log" || true)
[ "$n" -gt 0 ] || { cat "$S/slurm.log"; echo "error: no command went through srun" >&2; exit 1; }
echo "$n commands ran through srun in $(( $(date +%s) - start )) s (local and Slurm runs together)"

/usr/bin/python3 tests/pipelines/same_results.py "$S/local/chapter4/tiny" "$S/slurm/chapter4/tiny" --label-b "the Slurm run"
echo "test-slurm: passed"
