#!/usr/bin/env bash
# Installs the Debian packages pointjet needs to build, test and benchmark.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends \
  build-essential cmake git ca-certificates \
  libeigen3-dev libnanoflann-dev libcli11-dev \
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo \
  libgtest-dev libgmock-dev libbenchmark-dev \
  clang libclang-rt-14-dev  # the libFuzzer targets (scripts/run-fuzzers.sh)
