#!/usr/bin/env bash
# The third-party crates whose features differ between the README's two commands:
# `cargo run --release` (the root package `arns` alone, normal and build dependencies) and
# `cargo test --workspace --all-targets` (every member, dev-dependencies too). Each one
# printed would be compiled twice on a newcomer's machine; the root Cargo.toml turns their
# extra features on (its "one feature set" block) so that none is printed. Also printed: a
# crate that `cargo run` builds only for build scripts (a separate, unoptimised unit) while
# the tests need it at run time, which the first command then did not build. Exit 1 if any.
set -euo pipefail
cd "$(dirname "$0")/.."
a=$(mktemp) b=$(mktemp)
an=$(mktemp) bn=$(mktemp)
trap 'rm -f "$a" "$b" "$an" "$bn"' EXIT
cargo tree -p arns -e normal,build -f '{p}|{f}' --prefix none > "$a"
cargo tree --workspace -e normal,build,dev -f '{p}|{f}' --prefix none > "$b"
# Run-time (target) units only: no build dependencies.
cargo tree -p arns -e normal -f '{p}|{f}' --prefix none > "$an"
cargo tree --workspace -e normal,dev -f '{p}|{f}' --prefix none > "$bn"
python3 - "$a" "$b" "$an" "$bn" <<'PY'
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
run_rt, test_rt = load(sys.argv[3]), load(sys.argv[4])
diff = {k: sorted(test[k] - run[k]) for k in run if test.get(k, set()) - run[k]}
for k, v in sorted(diff.items()):
    print(f"{k}: the tests also enable {', '.join(v)}")
host_only = sorted(k for k in test_rt if k in run and k not in run_rt)
for k in host_only:
    print(f"{k}: built only for build scripts by `cargo run`, needed at run time by the tests")
print(f"feature-sets: {len(run)} crates in `cargo run`, {len(diff)} with other features under "
      f"the tests, {len(host_only)} built for build scripts only")
sys.exit(1 if diff or host_only else 0)
PY
