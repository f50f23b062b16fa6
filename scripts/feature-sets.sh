#!/usr/bin/env bash
# The third-party crates whose features differ between the README's two commands:
# `cargo run --release` (the root package `arns` alone, normal and build dependencies) and
# `cargo test --workspace --all-targets` (every member, dev-dependencies too). Each one
# printed would be compiled twice on a newcomer's machine; the root Cargo.toml turns their
# extra features on (its "one feature set" block) so that none is printed. Exit 1 if any is.
set -euo pipefail
cd "$(dirname "$0")/.."
a=$(mktemp) b=$(mktemp)
trap 'rm -f "$a" "$b"' EXIT
cargo tree -p arns -e normal,build -f '{p}|{f}' --prefix none > "$a"
cargo tree --workspace -e normal,build,dev -f '{p}|{f}' --prefix none > "$b"
python3 - "$a" "$b" <<'PY'
import sys
def load(path):
    d = {}
    for line in open(path):
        line = line.strip()
        if "|" not in line:
            continue
        pkg, feats = line.split("|", 1)
        pkg = pkg.replace("(*)", "").strip()
        if "(/" in pkg:  # a workspace member: its own features are not in question
            continue
        d.setdefault(pkg, set()).update(f.strip() for f in feats.replace("(*)", "").split(",") if f.strip())
    return d
run, test = load(sys.argv[1]), load(sys.argv[2])
diff = {k: sorted(test[k] - run[k]) for k in run if test.get(k, set()) - run[k]}
for k, v in sorted(diff.items()):
    print(f"{k}: the tests also enable {', '.join(v)}")
print(f"feature-sets: {len(run)} crates in `cargo run`, {len(diff)} with other features under the tests")
sys.exit(1 if diff else 0)
PY
