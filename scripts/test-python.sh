#!/usr/bin/env bash
# The Python package's test, as CI runs it: builds the wheel (pip wheel .) in a fresh
# virtual environment under build/, installs it there with pytest, tqdm, laspy and lazrs,
# builds the CLI (the tests compare the two bit for bit) and runs python/tests against the installed
# package, from outside the source tree. Extra arguments go to pytest.
#
#   scripts/test-python.sh                 # everything
#   scripts/test-python.sh -k cli          # a subset
#   POINTJET_CLI=/path/to/pointjet scripts/test-python.sh   # use a CLI built elsewhere
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
python=${PYTHON:-python3}
venv="$root/build/python-venv"
dist="$root/build/python-dist"

rm -rf "$venv" "$dist" build/python-wheel
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install -q --upgrade pip

if command -v ccache >/dev/null; then
  export CMAKE_ARGS="${CMAKE_ARGS:-} -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache"
fi
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}

# A fresh build folder: the wheel is built the way a user's `pip wheel .` builds it.
"$venv/bin/python" -m pip wheel --no-deps -w "$dist" -Cbuild-dir=build/python-wheel .
# laspy + lazrs: the LAS/LAZ tests compare with laspy, and LAZ goes through them; dask for
# the tiled runs on a LocalCluster.
"$venv/bin/python" -m pip install -q "$dist"/pointjet-*.whl pytest tqdm laspy lazrs "dask[distributed]"

if [[ -z "${POINTJET_CLI:-}" ]]; then
  if [[ ! -f build/CMakeCache.txt ]]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  fi
  cmake --build build --target pointjet_cli
  export POINTJET_CLI="$root/build/tools/pointjet"
fi
export POINTJET_REQUIRE_CLI=1  # and the installed package (conftest.py)

# From build/, so that `import pointjet` can only find the installed package.
cd build
"$venv/bin/python" -c 'import pointjet, sys; print("testing", pointjet.__file__)'
exec "$venv/bin/python" -m pytest "$root/python/tests" -q -p no:cacheprovider "$@"
