#!/usr/bin/env bash
# Installs the Debian 12 packages rewardc builds with; idempotent and quiet when all are present.
set -euo pipefail

packages=(
  cmake ninja-build g++ clang
  libboost-dev libeigen3-dev libfmt-dev catch2 libcli11-dev
  nlohmann-json3-dev libbenchmark-dev gnuplot-nox
  pybind11-dev python3-dev python3-numpy python3-pytest
  mypy python3-venv python3-pip python3-setuptools python3-wheel
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  sudo="sudo"
fi

echo "installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
