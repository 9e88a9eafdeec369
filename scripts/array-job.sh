#!/usr/bin/env bash
# The experiment as a batch-scheduler array job: each task runs one shard, a last step merges
# them. The merged runs, trade-off rows and tables are byte-identical to one unsharded
# `agvplan experiment` (tests/experiments.rs checks it). Written for Slurm; for PBS use
# `#PBS -J 1-4` and $PBS_ARRAY_INDEX, for SGE `#$ -t 1-4` and $SGE_TASK_ID.
#
#   sbatch --array=1-4 scripts/array-job.sh          # the shards, in parallel
#   sbatch --dependency=afterok:JOBID scripts/array-job.sh merge
#
# One protocol per job: PROTOCOL=new-map (default) or same-map; its outputs go to
# results/PROTOCOL/.
#
# `experiment --worlds K` the same way, one task a world (WORLDS=K; the array is 1-K):
#
#   WORLDS=5 sbatch --array=1-5 scripts/array-job.sh
#   WORLDS=5 sbatch --dependency=afterok:JOBID scripts/array-job.sh merge   # -> results/worlds.md
#
#SBATCH --job-name=agvplan-experiment
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
set -euo pipefail
cd "$(dirname "$0")/.."
A=target/release/agvplan
SHARDS=${SHARDS:-4}
PROTOCOL=${PROTOCOL:-new-map}
OUT=results/$PROTOCOL
WORLDS=${WORLDS:-}
if [ -n "$WORLDS" ]; then
  if [ "${1:-}" = merge ]; then
    files=()
    for i in $(seq 1 "$WORLDS"); do files+=("results/worlds/tradeoff-world-$i-of-$WORLDS.csv"); done
    "$A" merge --worlds "${files[@]}" --out-dir results --force
  else
    i=${SLURM_ARRAY_TASK_ID:-${PBS_ARRAY_INDEX:-${SGE_TASK_ID:?run as an array job, or set SLURM_ARRAY_TASK_ID}}}
    "$A" experiment --worlds "$WORLDS" --world "$i" --threads "${SLURM_CPUS_PER_TASK:-2}" --force
  fi
elif [ "${1:-}" = merge ]; then
  files=()
  for i in $(seq 1 "$SHARDS"); do files+=("$OUT/runs-shard-$i-of-$SHARDS.csv"); done
  "$A" merge "${files[@]}" --out-dir "$OUT" --force
else
  i=${SLURM_ARRAY_TASK_ID:-${PBS_ARRAY_INDEX:-${SGE_TASK_ID:?run as an array job, or set SLURM_ARRAY_TASK_ID}}}
  "$A" experiment --protocol "$PROTOCOL" --shard "$i/$SHARDS" --threads "${SLURM_CPUS_PER_TASK:-2}" --quiet --force
fi
