#!/usr/bin/env bash
# Makes the Rerun 0.36 CLI available (a real gRPC receiver and `rerun rrd compare/verify` for
# the live-stream tests) and prints the path of its binary. The PyPI wheel's `rerun` command is
# a Python wrapper that runs the binary as a child process; tests need the binary itself, so
# that stopping or killing the receiver reaches it. Uses a Python that already has
# rerun-sdk 0.36.x, else installs the wheel into a venv under /var/tmp (Debian's python3-venv).
set -euo pipefail
want="0.36."
venv=/var/tmp/arns-rerun-venv
binary_of() {
  "$1" -c 'import os, rerun_cli; print(os.path.join(os.path.dirname(rerun_cli.__file__), "rerun"))' 2>/dev/null
}
is_wanted() {
  local v
  v=$("$1" --version 2>&1 || true)
  case "$v" in *" $want"*) return 0 ;; *) return 1 ;; esac
}
for py in python3 "$venv/bin/python"; do
  if b=$(binary_of "$py") && is_wanted "$b"; then
    echo "$b"
    exit 0
  fi
done
if ! python3 -c 'import ensurepip, venv' 2>/dev/null; then
  echo "setup-rerun: installing python3-venv" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq python3-venv
fi
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install -q "rerun-sdk==0.36.*" >&2
binary_of "$venv/bin/python"
