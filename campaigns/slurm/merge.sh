#!/bin/bash
# The merge step, as a job that runs after the whole array succeeded:
#   jid=$(sbatch --parsable --array=0-63 campaigns/slurm/run-array.sh)
#   sbatch --dependency=afterok:$jid campaigns/slurm/merge.sh
#SBATCH --job-name=crosswind-merge
#SBATCH --time=00:30:00
set -euo pipefail
BIN="${CROSSWIND_BIN:-crosswind}"
: "${CROSSWIND_OUT:?set CROSSWIND_OUT to the result directory}"
exec "$BIN" merge "$CROSSWIND_OUT"
