#!/bin/bash
# Submits the sweep array (sweep.sbatch) and its merge (merge.sbatch), the merge to start
# only when every array task has succeeded. Prints the two job ids: ARRAY_ID MERGE_ID.
# ARNS and SWEEP_DIR are passed on to both jobs (sbatch exports the environment).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
array=$(sbatch --parsable "$here/sweep.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  "$here/merge.sbatch")
echo "$array ${merge%%;*}"
