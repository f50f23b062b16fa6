#!/bin/bash
# Merges the shards of sweep.sbatch into $SWEEP_DIR/merged: every variant's CSV and summary,
# sweep.json and sweep.csv, equal to an unsharded run's. Queued by submit.sh after the whole
# array has succeeded (--dependency=afterok:ARRAY_JOB_ID). Exit 2 (a missing, duplicate or
# foreign shard) leaves nothing written and names the shard files.
#SBATCH --job-name=arns-fig7-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=arns-fig7-merge-%j.out
set -euo pipefail
ARNS=${ARNS:-arns}
SWEEP_DIR=${SWEEP_DIR:-${SLURM_SUBMIT_DIR:-.}/sweep-fig7}
exec "$ARNS" sweep-merge "$SWEEP_DIR/merged" "$SWEEP_DIR/shards"
