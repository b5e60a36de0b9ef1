#!/usr/bin/env bash
# A private single-node Slurm on this machine for tests: munged, slurmctld and slurmd, each with
# its own socket, ports, state and logs under DIR, nothing system-wide touched.
#
#   tests/slurm/local_slurm.sh start DIR   # prints `export SLURM_CONF=DIR/slurm.conf`; exit 77
#                                          # (with the reason) when Slurm cannot start here
#   tests/slurm/local_slurm.sh stop DIR
set -euo pipefail
cmd=$1 dir=$2
skip() { echo "skipped: $*" >&2; exit 77; }
stop() {
  for p in slurmd slurmctld munged; do
    [ -f "$dir/$p.pid" ] && kill "$(cat "$dir/$p.pid")" 2>/dev/null || true
  done
  sleep 1
}
if [ "$cmd" = stop ]; then
  stop
  exit 0
fi
for b in munged slurmctld slurmd sbatch sinfo; do
  command -v "$b" > /dev/null || [ -x "/usr/sbin/$b" ] || skip "$b is not installed (Debian: slurm-wlm, munge)"
done
[ "$(id -u)" -eq 0 ] || skip "a private slurmd needs root here"
mkdir -p "$dir/state" "$dir/spool"
dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 2> /dev/null
chmod 600 "$dir/munge.key"
/usr/sbin/munged --socket="$dir/munge.socket" --key-file="$dir/munge.key" --pid-file="$dir/munged.pid" \
  --log-file="$dir/munged.log" --seed-file="$dir/munge.seed" --force 2> "$dir/munged.err" ||
  skip "munged did not start: $(cat "$dir/munged.err")"
# Ports: the first free pair from 16817.
port=16817
while (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null || (exec 3<> "/dev/tcp/127.0.0.1/$((port + 1))") 2> /dev/null; do
  port=$((port + 2))
done
host=$(hostname)
cat > "$dir/slurm.conf" <<CONF
ClusterName=hogeltest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"
/usr/sbin/slurmctld -f "$SLURM_CONF" || { stop; skip "slurmctld did not start: $(tail -3 "$dir/slurmctld.log" 2> /dev/null)"; }
/usr/sbin/slurmd -f "$SLURM_CONF" || { stop; skip "slurmd did not start: $(tail -3 "$dir/slurmd.log" 2> /dev/null)"; }
# Until the node is idle, or a daemon has died (then skipped with its log). No deadline: a slow
# machine is not a reason to skip; the caller's timeout catches a hang.
alive() { pgrep -f "$1 -f $SLURM_CONF" > /dev/null; }  # by command line: pid files come later
while alive slurmctld && alive slurmd; do
  if sinfo -h -o %t 2> /dev/null | grep -q idle; then
    echo "export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.5
done
stop
skip "a Slurm daemon stopped before the node became idle: $(tail -3 "$dir/slurmctld.log" "$dir/slurmd.log" 2>&1)"
