#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, from Debian's packages, for checking the job script by hand
# (tools/slurm/check.sh); not used by CI. Run as root on a Debian or Ubuntu machine (or container)
# without systemd: it starts munged, slurmctld and slurmd directly, as daemons.
#
#   sudo tools/slurm/setup-single-node.sh        # then: sinfo; tools/slurm/check.sh
#
# The node is this host with all its CPUs (nproc) and no cgroups (proctrack/linuxproc, task/none),
# so it also works in a container. Re-running the script stops the daemons it started and starts them
# again with a fresh configuration.
set -euo pipefail

export DEBIAN_FRONTEND=noninteractive
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update
    apt-get install -y slurm-wlm munge
fi

host="$(hostname -s)"
cpus="$(nproc)"
# Slurm refuses a node whose configured memory exceeds what it finds; leave a margin of 10 %.
mem_mb="$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)"
conf_dir=/etc/slurm
state=/var/spool/slurmctld
spool=/var/spool/slurmd
mkdir -p "$conf_dir" "$state" "$spool" /var/log/slurm /run/munge /var/lib/munge /var/log/munge

cat >"$conf_dir/slurm.conf" <<EOF
# Written by tools/slurm/setup-single-node.sh: one node, $host, with $cpus CPUs.
ClusterName=idcfd-single
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$state
SlurmdSpoolDir=$spool
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MaxArraySize=10001
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
# Debian's package reads /etc/slurm/slurm.conf; cgroup.conf is not needed with the plugins above.

# munge: a key (the package's postinst makes one; make it if it did not) and its daemon.
if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    if command -v mungekey >/dev/null; then mungekey --create --force; else
        dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null; fi
fi
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
chmod 0700 /etc/munge
chmod 0400 /etc/munge/munge.key

stop() { # the daemon's pid file, its name
    if [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; then
        kill "$(cat "$1")"
        for _ in $(seq 50); do kill -0 "$(cat "$1")" 2>/dev/null || break; sleep 0.1; done
    fi
}
stop /run/slurmd.pid
stop /run/slurmctld.pid
stop /run/munge/munged.pid

runuser -u munge -- munged
munge -n | unmunge >/dev/null
echo "munged: running"
slurmctld
slurmd
for _ in $(seq 60); do
    if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then break; fi
    sleep 1
done
sinfo
scontrol show node "$host" | grep -E 'State|CPUTot'
