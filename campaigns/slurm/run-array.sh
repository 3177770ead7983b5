#!/bin/bash
# One task of a crosswind job array: runs the shard SLURM_ARRAY_TASK_ID of
# SLURM_ARRAY_TASK_COUNT. Submit with
#   sbatch --array=0-(N-1) campaigns/slurm/run-array.sh
# after setting CROSSWIND_CAMPAIGN and CROSSWIND_OUT (and CROSSWIND_BIN if
# `crosswind` is not on PATH), e.g. with --export=ALL,CROSSWIND_CAMPAIGN=...
#SBATCH --job-name=crosswind
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
set -euo pipefail
BIN="${CROSSWIND_BIN:-crosswind}"
: "${CROSSWIND_CAMPAIGN:?set CROSSWIND_CAMPAIGN to the campaign file}"
: "${CROSSWIND_OUT:?set CROSSWIND_OUT to the result directory (shared by all tasks)}"
# --resume: a re-submitted array skips the shards that already finished.
exec "$BIN" run "$CROSSWIND_CAMPAIGN" --out "$CROSSWIND_OUT" --resume --no-progress \
    --threads "${SLURM_CPUS_PER_TASK:-1}"
