#!/usr/bin/env bash
# acf sweep as a Slurm job array: array task K of N flies shard K/N of the sweep
# (the units i with i mod N = K - 1) into $OUT/shard-K/ (part.json and the bag).
# The dependent job sweep_merge.sbatch then joins the parts into $OUT/merged/: the
# sweep.json, bag, plots and table one unsharded `acf sweep` writes.
#
# From the repository root, after `cargo build --release --workspace`, on a file
# system the compute nodes share:
#
#   jobid=$(sbatch --parsable deploy/slurm/sweep_array.sbatch)
#   sbatch --dependency=afterok:$jobid --export=ALL,OUT=bags/sweep-$jobid \
#       deploy/slurm/sweep_merge.sbatch
#
# afterok on an array job waits for every task to end with exit 0; a failed task
# leaves the merge pending (DependencyNeverSatisfied): remove $OUT/shard-K (a bag is
# never overwritten) and fly that shard again with
#   sbatch --array=K --export=ALL,OUT=bags/sweep-$jobid,SHARDS=N deploy/slurm/sweep_array.sbatch
# and submit the merge again (afterok on the new job).
#
# N is the array's size: `--array=1-N` below or on the sbatch line (the array must
# number its tasks 1..N, step 1). Settings, from the environment (sbatch passes it):
#   ACF         the acf binary (default ./target/release/acf)
#   PARAMS      the params file (default params/table2_correlation_rotor.yaml)
#   SWEEP_ARGS  more `acf sweep` flags, the same for every task (default: --in-process,
#               no DDS and no network namespace, and --workers = the task's CPUs)
#   OUT         where the shards go (default bags/sweep-<array job id>)
#   SHARDS      N, when a task is flown again alone (default: the array's size)
#
#SBATCH --job-name=acf-sweep
#SBATCH --array=1-4
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=acf-sweep-%A_%a.out

set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}"
: "${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with sbatch --array=1-N}"
if [ -z "${SHARDS:-}" ]; then
    if [ "${SLURM_ARRAY_TASK_MIN:-1}" != 1 ] ||
        [ "${SLURM_ARRAY_TASK_MAX:-$SLURM_ARRAY_TASK_COUNT}" != "$SLURM_ARRAY_TASK_COUNT" ]; then
        echo "sweep_array.sbatch: the array must be --array=1-N (or set SHARDS=N)" >&2
        exit 2
    fi
    SHARDS="$SLURM_ARRAY_TASK_COUNT"
fi

ACF="${ACF:-./target/release/acf}"
PARAMS="${PARAMS:-params/table2_correlation_rotor.yaml}"
SWEEP_ARGS="${SWEEP_ARGS:---in-process --workers ${SLURM_CPUS_PER_TASK:-1}}"
OUT="${OUT:-bags/sweep-${SLURM_ARRAY_JOB_ID:-local}}"
K="$SLURM_ARRAY_TASK_ID"
N="$SHARDS"

mkdir -p "$OUT"
# SWEEP_ARGS is split into words on purpose.
# shellcheck disable=SC2086
exec "$ACF" sweep "$PARAMS" $SWEEP_ARGS --quiet --shard "$K/$N" --out "$OUT/shard-$K"
