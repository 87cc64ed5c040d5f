#!/usr/bin/env bash
# Installs the Debian packages pointjet needs (scripts/debian-packages.txt).
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
mapfile -t packages < <(grep -v '^\s*#' "$(dirname "$0")/debian-packages.txt" | grep -v '^\s*$')
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${packages[@]}"
