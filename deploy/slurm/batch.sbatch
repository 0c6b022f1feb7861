#!/bin/bash
# A myodyn batch as a Slurm job array: task I of N runs the trials k with k mod N = I
# (myodyn reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT), each writing
# OUT/trials/<id>/ and OUT/shards/<I>-of-<N>.json; a dependent job merges them:
#
#   jid=$(sbatch --parsable --array=0-7 deploy/slurm/batch.sbatch manifest.toml results)
#   sbatch --dependency=afterok:$jid --wrap "myodyn batch --merge results"
#
# Re-submitting the same array resumes: finished trials are skipped. OUT must be on a file
# system every node sees (trials appear there by one rename each).
#SBATCH --job-name=myodyn-batch
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=500M
#SBATCH --time=01:00:00
#SBATCH --output=myodyn-batch-%A_%a.out
set -euo pipefail
MANIFEST=${1:?usage: sbatch --array=0-(N-1) batch.sbatch MANIFEST OUT}
OUT=${2:?usage: sbatch --array=0-(N-1) batch.sbatch MANIFEST OUT}
MYODYN=${MYODYN:-myodyn}
exec "$MYODYN" batch "$MANIFEST" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --timeout-s "${MYODYN_TIMEOUT_S:-600}"
