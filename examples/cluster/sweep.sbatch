#!/bin/bash
# One shard of Fig. 7's family per task of a Slurm job array: k_q,III ∈ {0.01, 0.02, 0.04}
# m/s per count × q̈_r,III ∈ {0.001, 0.002} m/s², 4 s each (6 variants, 2 per task).
# `arns sweep --shard auto` takes K and N from SLURM_ARRAY_TASK_ID/MIN/STEP/COUNT, so the
# array's size is the only place the number of shards is written. Submit with submit.sh
# (which also queues the merge); by hand: sbatch sweep.sbatch.
#
# Environment (sbatch exports the submitting shell's): ARNS the binary (default: `arns` on
# PATH), SWEEP_DIR where the shards and the merge go (default: ./sweep-fig7 in the submit
# directory, which must be on a file system every node sees).
#SBATCH --job-name=arns-fig7
#SBATCH --array=0-2
#SBATCH --cpus-per-task=1
#SBATCH --output=arns-fig7-%A_%a.out
set -euo pipefail

plan=(
  paper-fig7
  --set 'arns.control.classes[2].k_q.p=0.01,0.02,0.04'
  --set 'arns.control.classes[2].q_recovery_accel_rad_per_s2=0.001,0.002'
  --set 'duration_s=4'
)

ARNS=${ARNS:-arns}
SWEEP_DIR=${SWEEP_DIR:-${SLURM_SUBMIT_DIR:-.}/sweep-fig7}
# A task that finds its outputs complete (a requeued or resubmitted array) runs nothing.
exec "$ARNS" sweep "${plan[@]}" --shard auto --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$SWEEP_DIR/shards"
