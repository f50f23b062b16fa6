#!/usr/bin/env bash
# The README's test command: install system deps, then build and run the whole test suite
# with the project's one cargo profile (release), into ./target or $CARGO_TARGET_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
# check-jsonschema (PyPI), the independent validator of the scenario JSON Schema tests
# (tests/cli/schema.rs).
python3 -c "import check_jsonschema" 2>/dev/null || python3 -m pip install -q "check-jsonschema==0.40.0"
# The Rerun CLI for the live-stream tests (a real gRPC receiver, rrd compare/verify).
ARNS_RERUN="$(bash scripts/setup-rerun.sh)"
export ARNS_RERUN
cargo test --release --workspace --all-targets --no-fail-fast "$@"
