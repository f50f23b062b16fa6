#!/usr/bin/env bash
# Identity of two builds' outputs for every embedded scenario: a refactor that must not change
# behaviour is checked with it against the binary of the commit before it.
#
#   bash scripts/identity.sh BASE_ARNS NEW_ARNS [SCENARIO...]
#
# For each scenario (default: every one `arns list` names) both binaries run
# `arns run S --csv --summary --rrd` and `arns show S`. Compared:
# - stdout of `run` and `show` (and the stderr of `show`), byte for byte;
# - every CSV column the base wrote, by name, value for value as text (columns only the new
#   build writes are listed as additions);
# - every summary field the base wrote, recursively, as JSON values (new fields listed);
# - the two `.rrd` files with `rerun rrd compare` (ARNS_RERUN or `rerun` on PATH; skipped with
#   a note when neither is there).
# Exit 0 when everything the base wrote is unchanged; 1 with the differences otherwise.
set -euo pipefail
base=$(realpath "$1")
new=$(realpath "$2")
shift 2
rerun_bin=${ARNS_RERUN:-$(command -v rerun || true)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ $# -gt 0 ]; then
  scenarios=("$@")
else
  mapfile -t scenarios < <("$base" list | awk '{print $1}')
fi
fail=0
for s in "${scenarios[@]}"; do
  for side in base new; do
    bin=$base
    [ "$side" = new ] && bin=$new
    d="$work/$side"
    mkdir -p "$d"
    (cd "$d" && "$bin" run "$s" --csv "$s.csv" --summary "$s.json" --rrd "$s.rrd" > "$s.out" 2> "$s.err") || true
    (cd "$d" && "$bin" show "$s" > "$s.show" 2> "$s.show-err") || true
  done
  for f in out show show-err; do
    if ! cmp -s "$work/base/$s.$f" "$work/new/$s.$f"; then
      echo "identity: $s: $f differs"
      diff "$work/base/$s.$f" "$work/new/$s.$f" | head -20
      fail=1
    fi
  done
  python3 - "$work/base/$s" "$work/new/$s" "$s" <<'PY' || fail=1
import csv, json, sys
base, new, name = sys.argv[1:]
bad = False
with open(base + ".csv") as a, open(new + ".csv") as b:
    ra, rb = csv.reader(a), csv.reader(b)
    ha, hb = next(ra), next(rb)
    missing = [c for c in ha if c not in hb]
    if missing:
        print(f"identity: {name}: CSV columns gone: {missing}")
        bad = True
    added = [c for c in hb if c not in ha]
    idx = [(c, ha.index(c), hb.index(c)) for c in ha if c in hb]
    rows = 0
    for la, lb in zip(ra, rb):
        rows += 1
        for c, i, j in idx:
            if la[i] != lb[j]:
                print(f"identity: {name}: CSV row {rows} column {c}: {la[i]} -> {lb[j]}")
                bad = True
                break
        if bad:
            break
    if next(ra, None) is not None or next(rb, None) is not None:
        print(f"identity: {name}: CSV row counts differ")
        bad = True
print(f"identity: {name}: CSV {rows} rows, {len(idx)} columns equal; added: {added if added else 'none'}")
sa, sb = json.load(open(base + ".json")), json.load(open(new + ".json"))
added_fields = []
def walk(x, y, path):
    global bad
    if isinstance(x, dict) and isinstance(y, dict):
        for k in x:
            if k not in y:
                print(f"identity: {name}: summary field gone: {path}.{k}")
                bad = True
            else:
                walk(x[k], y[k], f"{path}.{k}")
        added_fields.extend(f"{path}.{k}" for k in y if k not in x)
    elif isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
        for i, (u, v) in enumerate(zip(x, y)):
            walk(u, v, f"{path}[{i}]")
    elif x != y:
        print(f"identity: {name}: summary {path}: {x!r} -> {y!r}")
        bad = True
walk(sa, sb, "")
print(f"identity: {name}: summary equal; added: {added_fields if added_fields else 'none'}")
sys.exit(1 if bad else 0)
PY
  if [ -n "$rerun_bin" ]; then
    if out=$("$rerun_bin" rrd compare "$work/base/$s.rrd" "$work/new/$s.rrd" 2>&1); then
      echo "identity: $s: rrd equal"
    else
      echo "identity: $s: rrd differs: $(echo "$out" | head -5)"
      fail=1
    fi
  else
    echo "identity: $s: rrd not compared (no rerun CLI: set ARNS_RERUN)"
  fi
done
[ $fail -eq 0 ] && echo "identity: all ${#scenarios[@]} scenarios unchanged" || echo "identity: differences found"
exit $fail
