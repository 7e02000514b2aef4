#!/usr/bin/env bash
# The merge step of deploy/slurm/sweep_array.sbatch: a job submitted with
# --dependency=afterok:<array job id> once the array is queued,
#
#   jobid=$(sbatch --parsable deploy/slurm/sweep_array.sbatch)
#   sbatch --dependency=afterok:$jobid --export=ALL,OUT=bags/sweep-$jobid \
#       deploy/slurm/sweep_merge.sbatch
#
# joins $OUT/shard-*/part.json into $OUT/merged/ with `acf sweep merge`. The merge
# refuses, naming the part file, a missing or duplicate shard, parts of another N, and
# parts of another sweep (other flags, parameters or commit). Settings:
#   ACF   the acf binary (default ./target/release/acf)
#   OUT   the array's output directory (required)
#
#SBATCH --job-name=acf-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=acf-sweep-merge-%j.out

set -euo pipefail

ACF="${ACF:-./target/release/acf}"
: "${OUT:?set OUT to the output directory of the array job (sbatch --export=ALL,OUT=...)}"

shopt -s nullglob
parts=("$OUT"/shard-*/part.json)
if [ ${#parts[@]} -eq 0 ]; then
    echo "sweep_merge.sbatch: no $OUT/shard-*/part.json" >&2
    exit 1
fi
exec "$ACF" sweep merge "${parts[@]}" --out "$OUT/merged"
