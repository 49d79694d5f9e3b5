#!/usr/bin/env bash
# A Slurm job array running one experiment of rewardc_experiments in shards: task K of N runs
# the (configuration, seed) runs with index i % N == K, each writing its own result file in the
# shared --out directory. Resubmitting after a kill or a timeout redoes only the missing runs;
# the task that finds every run done writes the CSVs (or run the same command once more).
#
#   sbatch --array=0-15 examples/experiments/slurm/sweep.sbatch figure1 --seeds 10
#   EXPERIMENTS=/path/to/build/examples/experiments/rewardc_experiments OUT=/shared/dir sbatch ...
#
#SBATCH --job-name=rewardc-experiments
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=rewardc-experiments-%A_%a.out
set -euo pipefail

experiment="${1:?usage: sbatch --array=0-(N-1) sweep.sbatch figure1|figure3|fruit [options]}"
shift
exe="${EXPERIMENTS:-${SLURM_SUBMIT_DIR:-.}/build/examples/experiments/rewardc_experiments}"
out="${OUT:-${SLURM_SUBMIT_DIR:-.}/experiments-out}"
task="${SLURM_ARRAY_TASK_ID:?run this script as a job array: sbatch --array=0-(N-1)}"
# Slurm numbers tasks from --array's first index; shards are 0 .. N-1, so start arrays at 0.
count="${SLURM_ARRAY_TASK_COUNT:?}"

exec "$exe" "$experiment" --out "$out" --shard "$task/$count" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --no-progress "$@"
