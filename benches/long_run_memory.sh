#!/usr/bin/env bash
# Memory of a long recording: finger-press stretched to DURATION simulated seconds (default
# 3600), written with --rrd and --csv; prints the peak RSS (`/usr/bin/time -f %M`), the wall
# time, the .rrd and CSV sizes, the number of CSV rows (expected: DURATION / T_s) and the
# result of `rerun rrd verify` on the file. A --no-rrd run of the same file gives the baseline.
#   benches/long_run_memory.sh [DURATION]      (after cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:-3600}
target=$(cargo metadata --format-version 1 --no-deps |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
arns="$target/release/arns"
rerun=$(bash scripts/setup-rerun.sh)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$arns" show finger-press | python3 -c "
import json, sys; v = json.load(sys.stdin); v['duration_s'] = $duration; json.dump(v, sys.stdout)" \
  > "$work/long.json"
/usr/bin/time -f '%M KB %e s' -o "$work/base" "$arns" run "$work/long.json" --no-rrd >/dev/null
echo "--no-rrd: peak RSS and wall time: $(cat "$work/base")"
/usr/bin/time -f '%M KB %e s' -o "$work/rec" \
  "$arns" run "$work/long.json" --rrd "$work/long.rrd" --csv "$work/long.csv" >/dev/null
echo "--rrd --csv: peak RSS and wall time: $(cat "$work/rec")"
echo ".rrd $(du -m "$work/long.rrd" | cut -f1) MB, CSV $(du -m "$work/long.csv" | cut -f1) MB," \
  "$(($(wc -l < "$work/long.csv") - 1)) CSV rows"
if "$rerun" rrd verify "$work/long.rrd" >"$work/verify" 2>&1; then
  echo "rerun rrd verify: ok"
else
  echo "rerun rrd verify: FAILED"; tail -5 "$work/verify"; exit 1
fi
