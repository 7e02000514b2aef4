#!/usr/bin/env bash
# acf paper as a Slurm job array: array task K of N flies shard K/N of the paper's
# cases (the selected cases i, in the report's order, with i mod N = K - 1) into the
# shared $OUT: the runs under $OUT/runs/ and the part $OUT/part-K-of-N.json. The
# dependent job paper_merge.sbatch then writes $OUT/paper.md, paper.json and the plots
# as one `acf paper` run writes them.
#
# From the repository root, after `cargo build --release --workspace`, on a file
# system the compute nodes share:
#
#   jobid=$(sbatch --parsable deploy/slurm/paper_array.sbatch)
#   sbatch --dependency=afterok:$jobid --export=ALL,OUT=bags/paper-$jobid \
#       deploy/slurm/paper_merge.sbatch
#
# The six cases take 1 to 15 min each on one core: --array=1-6 flies one case per
# task. A case that fails makes its task exit 1 (its part is written all the same),
# which leaves the afterok merge pending: submit the merge without the dependency to
# report the failure as one run would.
#
# Settings, from the environment (sbatch passes it):
#   ACF         the acf binary (default ./target/release/acf)
#   PAPER_ARGS  more `acf paper` flags, the same for every task (--only, -p, --params-dir)
#   OUT         the shared output directory (default bags/paper-<array job id>)
#   SHARDS      N, when a task is flown again alone (`sbatch --array=K`; default: the
#               array's size)
#
#SBATCH --job-name=acf-paper
#SBATCH --array=1-6
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=acf-paper-%A_%a.out

set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}"
: "${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with sbatch --array=1-N}"
if [ -z "${SHARDS:-}" ]; then
    if [ "${SLURM_ARRAY_TASK_MIN:-1}" != 1 ] ||
        [ "${SLURM_ARRAY_TASK_MAX:-$SLURM_ARRAY_TASK_COUNT}" != "$SLURM_ARRAY_TASK_COUNT" ]; then
        echo "paper_array.sbatch: the array must be --array=1-N (or set SHARDS=N)" >&2
        exit 2
    fi
    SHARDS="$SLURM_ARRAY_TASK_COUNT"
fi

ACF="${ACF:-./target/release/acf}"
PAPER_ARGS="${PAPER_ARGS:-}"
OUT="${OUT:-bags/paper-${SLURM_ARRAY_JOB_ID:-local}}"

mkdir -p "$OUT"
# PAPER_ARGS is split into words on purpose.
# shellcheck disable=SC2086
exec "$ACF" paper $PAPER_ARGS --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$OUT"
