#!/usr/bin/env bash
# Prints the sweep plan of examples/cluster/sweep.sbatch (its `plan=(...)` array: the
# scenario and the --set arguments), one argument per line, so the Kubernetes manifest check
# and the single-node Slurm run use the very plan the job-array script runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash -c 'eval "$(sed -n "/^plan=(/,/^)/p" "$1")"; printf "%s\n" "${plan[@]}"' _ \
  examples/cluster/sweep.sbatch
