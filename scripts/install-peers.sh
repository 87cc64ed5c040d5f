#!/usr/bin/env bash
# Installs the peers for bench/peers (the CGAL / PCL comparison): optional for pointjet.
#   bash scripts/install-peers.sh          CGAL (header-only) + TBB, and PCL
#   bash scripts/install-peers.sh --no-pcl CGAL + TBB only (PCL is a large install)
# PCL on Debian 12: its PCLConfig.cmake does not configure (VTK wants MPI::MPI_C), so
# bench/peers links the few PCL libraries MLS needs by hand; libpcl-dev still has to be
# installed for its headers and libraries.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
packages=(libcgal-dev libtbb-dev libgmp-dev libmpfr-dev)
if [ "${1:-}" != "--no-pcl" ]; then packages+=(libpcl-dev liblz4-dev); fi
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${packages[@]}"
