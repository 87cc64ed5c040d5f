#!/usr/bin/env bash
# Installs the peers for bench/peers (the CGAL / PCL / Open3D comparison): optional for
# pointjet.
#   bash scripts/install-peers.sh             CGAL (header-only) + TBB, PCL and Open3D
#   bash scripts/install-peers.sh --no-pcl    without PCL (a large install)
#   bash scripts/install-peers.sh --no-open3d without Open3D
# PCL on Debian 12: its PCLConfig.cmake does not configure (VTK wants MPI::MPI_C), so
# bench/peers links the few PCL libraries MLS needs by hand; libpcl-dev still has to be
# installed for its headers and libraries.
# Open3D: the pip wheel (0.20.0; PYTHON, default python3, must be a CPython it has a wheel
# for: 3.8 - 3.11 on x86_64 Linux), which needs libusb-1.0-0, libgl1 and libgomp1 to
# import. bench/peers runs bench/peers/open3d_peers.py with that Python (--python).
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
pcl=1
open3d=1
for arg in "$@"; do
  case "$arg" in
    --no-pcl) pcl=0 ;;
    --no-open3d) open3d=0 ;;
    *) echo "install-peers.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done
packages=(libcgal-dev libtbb-dev libgmp-dev libmpfr-dev)
if [ "$pcl" = 1 ]; then packages+=(libpcl-dev liblz4-dev); fi
if [ "$open3d" = 1 ]; then packages+=(libusb-1.0-0 libgl1 libgomp1); fi
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${packages[@]}"
if [ "$open3d" = 1 ]; then
  PYTHON="${PYTHON:-python3}"
  "$PYTHON" -m pip install open3d==0.20.0
  "$PYTHON" -c "import open3d; print('Open3D', open3d.__version__, 'imports')"
fi
