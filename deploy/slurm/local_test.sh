#!/bin/bash
# A single-node Slurm on this machine (Debian's slurm-wlm: slurmctld + slurmd on localhost),
# then deploy/slurm/batch.sbatch as a 3-task array over MANIFEST and the merge, and a check
# that the merged dataset equals an unsharded run's. Needs root (it writes /etc/slurm and
# starts munged, slurmctld, slurmd; stop them with the pids it prints).
#   bash deploy/slurm/local_test.sh MYODYN_BINARY MANIFEST WORKDIR
set -euo pipefail
BIN=$(realpath "${1:?myodyn binary}"); MANIFEST=$(realpath "${2:?manifest}"); WORK=$(realpath -m "${3:?work dir}")
REPO=$(cd "$(dirname "$0")/../.." && pwd)
command -v slurmctld >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm
mkdir -p "$WORK" /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /etc/munge
[ -s /etc/munge/munge.key ] || { dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null; }
chown -R munge:munge /etc/munge /run/munge 2>/dev/null || true; chmod 400 /etc/munge/munge.key
pgrep -x munged >/dev/null || su -s /bin/sh munge -c munged 2>/dev/null || munged --force
H=$(hostname -s); CPUS=$(nproc)
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=local
SlurmctldHost=$H
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
MpiDefault=none
NodeName=$H NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
rm -f /etc/slurm/cgroup.conf   # Slurm 22.05 (Debian 12) has no CgroupPlugin=disabled: autodetect
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd
echo "munged $(pgrep -x munged) slurmctld $(pgrep -x slurmctld) slurmd $(pgrep -x slurmd)"
for _ in $(seq 30); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 1; done
sinfo
cd "$WORK"; rm -rf sharded whole
jid=$(MYODYN="$BIN" sbatch --parsable --array=0-2 --cpus-per-task=1 --export=ALL,MYODYN="$BIN" "$REPO/deploy/slurm/batch.sbatch" "$MANIFEST" "$WORK/sharded")
echo "array job $jid"
srun --dependency=afterok:"$jid" -n1 "$BIN" batch --merge "$WORK/sharded"
sacct -j "$jid" 2>/dev/null || squeue
"$BIN" batch "$MANIFEST" --out "$WORK/whole" --jobs 2 >/dev/null 2>&1
ls "$WORK/sharded/shards"
diff -r "$WORK/sharded/dataset" "$WORK/whole/dataset" && echo "merged Slurm shards = unsharded run: dataset/ identical"
