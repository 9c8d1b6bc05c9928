#!/usr/bin/env bash
# Installs what `make` needs on a fresh Debian 12 machine: the Debian packages listed below and a
# project venv (.venv/) with the harness installed in it. Idempotent and quick when all is there.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"

debs=(build-essential pkg-config clang libclang-rt-14-dev libode-dev libccd-dev liblcm-dev liblcm-bin
      libeigen3-dev libglib2.0-dev iproute2 util-linux)
missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

py=${PYTHON:-python3}
stamp=.venv/.setup-stamp
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $($py --version)"
  "$py" -m venv .venv
fi
if [ ! -f "$stamp" ] || [ harness/pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing the harness and its Python packages into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e "harness[dev]"
  touch "$stamp"
fi
