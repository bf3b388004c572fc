#!/usr/bin/env bash
# Installs every build and test dependency from Debian's packages (run as root).
# Does nothing when they are all present already.
set -euo pipefail
# chromium is for the dashboard's page test only (measured: 25 packages the
# CI image lacks, 124 MB to download, ~33 s to install).
# iproute2 gives scripts/netns-run.sh its `ip` (loopback and the multicast
# route inside the tests' private network namespace).
packages=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  libeigen3-dev libceres-dev libnlopt-cxx-dev liblcm-dev liblcm-bin
  libfmt-dev libgtest-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libspdlog-dev libbenchmark-dev libpugixml-dev python3
  libcpp-httplib-dev libjs-chart.js libpng-dev chromium
  gnuplot-nox liblzma-dev xz-utils
  iproute2
  libsodium-dev python3-pip
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} > 0)); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "install-deps: need root to install: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" </dev/null
fi
# Python's lcm (PyPI; Debian has none) for the external-control tests and
# examples/python/signed_controller.py, into the python3 CMake finds (the
# first on PATH). Only when it is not there already.
python=$(command -v python3)
if ! "$python" -c 'import lcm' 2>/dev/null; then
  pip_args=()
  # Debian's own python3 is externally managed (PEP 668).
  [[ $python == /usr/bin/python3 ]] && pip_args+=(--break-system-packages)
  "$python" -m pip install -q "${pip_args[@]}" lcm==1.5.3
fi
