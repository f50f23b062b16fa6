#!/usr/bin/env bash
# Byte identity of two `arns` builds over every embedded scenario: CSV trace, summary JSON,
# `arns run` stdout and stderr, `arns show`, `arns compare` report and the `.rrd` (equal by
# `rerun rrd compare`, which ignores the recording id and timestamps).
#
#   scripts/byte-identity.sh OLD_ARNS NEW_ARNS [WORKDIR]
#
# Exits 0 when everything is identical; prints every difference otherwise.
set -u
old=$1 new=$2 work=${3:-$(mktemp -d)}
mkdir -p "$work/old" "$work/new"
fail=0
for s in $("$new" list | awk '{print $1}'); do
  for side in old new; do
    bin=$old; [ $side = new ] && bin=$new
    d="$work/$side"
    (cd "$d" && "$bin" run "$s" --rrd "$s.rrd" --csv "$s.csv" --summary "$s.json" \
        >"$s.stdout" 2>"$s.stderr"; echo $? >"$s.rc"
     "$bin" show "$s" >"$s.show" 2>&1
     "$bin" compare "$s" --out "cmp-$s" >"$s.compare" 2>&1 || true)
  done
  for ext in csv json stdout stderr rc show compare; do
    cmp -s "$work/old/$s.$ext" "$work/new/$s.$ext" || { echo "DIFF $s.$ext"; fail=1; }
  done
  for f in compare.json compare.md arns.csv baseline.csv; do
    cmp -s "$work/old/cmp-$s/$f" "$work/new/cmp-$s/$f" || { echo "DIFF cmp-$s/$f"; fail=1; }
  done
  if ! rerun rrd compare "$work/old/$s.rrd" "$work/new/$s.rrd" >/dev/null 2>&1; then
    echo "DIFF $s.rrd"; fail=1
  fi
done
[ $fail = 0 ] && echo "identical: every embedded scenario (csv, summary, stdout, stderr, exit code, show, compare, rrd)"
exit $fail
