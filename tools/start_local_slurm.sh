#!/usr/bin/env bash
# A single-node Slurm on this machine for the tests (tests/slurm): munged, slurmctld and slurmd
# as root, one node (this host: its CPUs and memory) in one partition, no cgroups, no accounting.
# Its config and state are in STATE (default /var/tmp/ramppi-slurm); clients find it with
#   export SLURM_CONF=STATE/slurm.conf
# It uses the ports 16817/16818 so that it does not meet a real Slurm on the standard ones.
# Running it again while it is up does nothing. `tools/start_local_slurm.sh --stop` stops it.
# Needs root and Debian's slurm-wlm and munge (tools/install_deps.sh --slurm installs them).
set -euo pipefail
STATE=/var/tmp/ramppi-slurm
stop=0
for a in "$@"; do
  case "$a" in
    --stop) stop=1 ;;
    *) STATE="$a" ;;
  esac
done
conf="$STATE/slurm.conf"
export SLURM_CONF="$conf"

stop_daemon() {  # pid file
  if [ -f "$1" ]; then
    local pid
    pid=$(cat "$1")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    rm -f "$1"
  fi
}
if [ "$stop" = 1 ]; then
  stop_daemon "$STATE/slurmd.pid"
  stop_daemon "$STATE/slurmctld.pid"
  echo "local Slurm stopped ($STATE)"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then echo "start_local_slurm.sh: needs root (it starts munged, slurmctld, slurmd)" >&2; exit 2; fi
for b in slurmctld slurmd sbatch munged; do
  command -v "$b" >/dev/null || { echo "start_local_slurm.sh: $b not found: apt-get install slurm-wlm munge" >&2; exit 2; }
done

if [ -f "$conf" ] && [ -f "$STATE/slurmctld.pid" ] && kill -0 "$(cat "$STATE/slurmctld.pid")" 2>/dev/null &&
   timeout 10 sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
  echo "local Slurm already up: export SLURM_CONF=$conf"
  exit 0
fi

# munge: a key, and munged as the munge user (or root where that user is missing).
mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
if id munge >/dev/null 2>&1; then
  chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
  chmod 0700 /etc/munge /var/lib/munge /var/log/munge
  chmod 0755 /run/munge
  chmod 0400 /etc/munge/munge.key
fi
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  if id munge >/dev/null 2>&1; then
    runuser -u munge -- munged
  else
    munged --force
  fi
  for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
fi
munge -n | unmunge >/dev/null || { echo "start_local_slurm.sh: munged does not answer" >&2; exit 3; }

host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
mkdir -p "$STATE/ctld" "$STATE/d"
cat > "$conf" <<EOF
# A one-node Slurm for ramppi's tests (tools/start_local_slurm.sh).
ClusterName=ramppi-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=30
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

stop_daemon "$STATE/slurmd.pid"
stop_daemon "$STATE/slurmctld.pid"
slurmctld -f "$conf" -i
slurmd -f "$conf"
for _ in $(seq 100); do
  if timeout 5 sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    echo "local Slurm up ($host, $cpus CPUs, $mem_mb MB): export SLURM_CONF=$conf"
    exit 0
  fi
  sleep 0.2
done
echo "start_local_slurm.sh: the node did not come up; sinfo says:" >&2
sinfo -N -l >&2 || true
tail -n 20 "$STATE/slurmctld.log" "$STATE/slurmd.log" >&2 || true
exit 4
