#!/usr/bin/env bash
# Installs the system packages aRNS-sim needs on Debian bookworm (run as root).
#   libmujoco-dev  MuJoCo 2.2.2 headers + library (linked by crates/mujoco-sys)
#   libclang-dev   libclang for bindgen (generates the MuJoCo bindings at build time)
#   libxml2-utils  xmllint, which validates `arns check --junit` output against the JUnit XSD
# Idempotent: does nothing (and needs no network) when all are already installed.
set -euo pipefail
pkgs=(libmujoco-dev libclang-dev libxml2-utils)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}"
fi
mj=$(dpkg-query -W -f='${Version}' libmujoco-dev)
case "$mj" in
  2.2.2*) ;;
  *) echo "setup: expected libmujoco-dev 2.2.2, found $mj" >&2; exit 1 ;;
esac
