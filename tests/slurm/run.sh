#!/usr/bin/env bash
# A sweep on a real cluster engine: a single-node Slurm (Debian's slurm-wlm
# and munge), started here in a scratch folder and stopped at the end.
#
#   tests/slurm/run.sh path/to/casimir
#
# Writes a slurm.conf for this host (its CPUs as `slurmd -C` reports them),
# starts munged, slurmctld and slurmd as the current user, submits
# `sbatch --array=0-3 --wait` of a small Case III sweep with `--shard auto`
# (each task takes SLURM_ARRAY_TASK_ID/COUNT), merges the four parts with
# `casimir merge`, and compares the result with the one-process run, byte
# for byte. It is also the template for a real cluster: the sbatch line is
# what a user submits (docs/cluster.md).
set -euo pipefail
bin=$(realpath "$1")
work=$(mktemp -d /tmp/casimir-slurm.XXXXXX)
host=$(hostname -s)
user=$(id -un)
cleanup() {
  for pid in "$work"/*.pid; do [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true; done
  sleep 1
  if [ "${KEEP_SLURM_LOGS:-0}" != 1 ]; then rm -rf "$work"; else echo "logs in $work"; fi
}
trap cleanup EXIT

# munge: a key of our own and a socket in the scratch folder.
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$work/munge"; chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munge/log" --seed-file="$work/munge/seed"

cpus=$(slurmd -C | tr ' ' '\n' | sed -n 's/^CPUs=//p')
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=casimir
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldPort=26817
SlurmdPort=26818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=casimir Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -i
slurmd
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o "%P %T %c" | grep -q idle || { echo "slurm did not come up:"; tail -5 "$work"/*.log; exit 1; }

sweep=(sweep --case III --param m0=0.2:0.8:7 --grid 8x16 --t-max 1500 --x0=0.5,0.1,-0.08)
sbatch --array=0-3 --wait --quiet --cpus-per-task=1 \
  --output="$work/part-%a.csv" --error="$work/part-%a.err" \
  --wrap "$bin ${sweep[*]} --shard auto"
"$bin" merge "$work"/part-*.csv --out "$work/merged.csv"
"$bin" "${sweep[@]}" > "$work/whole.csv" 2>/dev/null
if cmp -s "$work/merged.csv" "$work/whole.csv"; then
  echo "slurm: sbatch --array=0-3 of a 7-value sweep, merged, is the one-process run byte for byte ($(($(wc -l < "$work/whole.csv") - 1)) rows)"
else
  echo "slurm: the merged sweep differs from the one-process run"; diff "$work/merged.csv" "$work/whole.csv" | head; exit 1
fi
