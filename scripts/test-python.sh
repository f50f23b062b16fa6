#!/usr/bin/env bash
# Builds the Python package (python/, maturin) into a virtual environment with the pinned
# versions of python/requirements-test.txt, installs the wheel and runs its tests with pytest
# against the `arns` binary of the same build (the replay and config tests compare the two).
# A run that collects no test fails. The venv lives under the target dir (reused when its
# pins are unchanged): $CARGO_TARGET_DIR/python-venv, or ./target/python-venv.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-$PWD/target}"
venv="$target/python-venv"
req=python/requirements-test.txt
if ! cmp -s "$req" "$venv/requirements-test.txt" 2>/dev/null; then
  echo "test-python: creating $venv"
  python3 -m venv --clear "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check -r "$req"
  cp "$req" "$venv/requirements-test.txt"
fi
# The whole workspace, as .ci/run and scripts/test.sh build it (nothing to do after them):
# `--bin arns` alone would unify other dependency features and rebuild rerun.
cargo build --release --workspace --all-targets
export ARNS_BIN="$target/release/arns"
wheels="$target/python-wheels"
rm -rf "$wheels"
"$venv/bin/maturin" build --release --quiet -m python/Cargo.toml -o "$wheels"
"$venv/bin/pip" install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheels"/arns-*.whl
# pytest exits with 5 when it collects no test: `set -e` makes that a failure.
"$venv/bin/python" -m pytest -p no:cacheprovider python/tests "$@"
