#!/usr/bin/env bash
# Slurm job array for `herd batch`: one shard per array task, each writing its own results file.
#
#   sbatch --array=0-15 scripts/batch-slurm.sbatch data/experiments/table1.json results/table1 \
#          --trials 70 --sweep herd.noise.motion=1.866,3.732,4.478
#   # when every task has finished (or: sbatch --dependency=afterok:<jobid> ...):
#   herd batch --merge -o results/table1.jsonl results/table1.shard-*.jsonl
#   herd summarize results/table1.jsonl
#
# Every shard runs the tasks t with t % N == I of the same task list, so the merge holds each trial once, with the
# same lines a single-machine run gives. A task that is pre-empted or killed can simply be resubmitted
# (sbatch --array=<I> ...): it resumes its own results file and skips the trials already there.
#SBATCH --job-name=herd-batch
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=herd-batch-%A_%a.log
set -euo pipefail
scenario="$1"; prefix="$2"; shift 2
herd="${HERD:-herd}"
index="${SLURM_ARRAY_TASK_ID:?run through sbatch --array}"
count="${SLURM_ARRAY_TASK_COUNT:?run through sbatch --array=0-(N-1)}"
min="${SLURM_ARRAY_TASK_MIN:-0}"
mkdir -p "$(dirname "$prefix")"
exec "$herd" batch "$scenario" "$@" --shard "$((index - min))/$count" --jobs "${SLURM_CPUS_PER_TASK:-1}" -q \
  -o "$prefix.shard-$((index - min)).jsonl"
