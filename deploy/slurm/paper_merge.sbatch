#!/usr/bin/env bash
# The merge step of deploy/slurm/paper_array.sbatch, submitted with
# --dependency=afterok:<array job id>:
#
#   jobid=$(sbatch --parsable deploy/slurm/paper_array.sbatch)
#   sbatch --dependency=afterok:$jobid --export=ALL,OUT=bags/paper-$jobid \
#       deploy/slurm/paper_merge.sbatch
#
# writes $OUT/paper.md, paper.json and the plots from $OUT/part-*-of-*.json with
# `acf paper merge` (paper.md says it was merged, and from which shard commands).
# Settings:
#   ACF   the acf binary (default ./target/release/acf)
#   OUT   the array's output directory (required)
#
#SBATCH --job-name=acf-paper-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=acf-paper-merge-%j.out

set -euo pipefail

ACF="${ACF:-./target/release/acf}"
: "${OUT:?set OUT to the output directory of the array job (sbatch --export=ALL,OUT=...)}"

shopt -s nullglob
parts=("$OUT"/part-*-of-*.json)
if [ ${#parts[@]} -eq 0 ]; then
    echo "paper_merge.sbatch: no $OUT/part-*-of-*.json" >&2
    exit 1
fi
exec "$ACF" paper merge "${parts[@]}" --out "$OUT"
