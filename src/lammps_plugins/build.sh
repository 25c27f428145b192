#!/usr/bin/env bash
# Idempotent build of the granular/paper LAMMPS plugin; prints the .so path.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILDDIR="${SHEARCAL_PLUGIN_BUILDDIR:-$HERE/build}"
# The wheel's headers, wherever this Python keeps site-packages (no hard-coded version).
PY="${SHEARCAL_PYTHON:-$ROOT/.venv/bin/python}"
[ -x "$PY" ] || PY=python3
LMPINC="$("$PY" -c 'import importlib.util, os; s = importlib.util.find_spec("lammps"); print(os.path.join(list(s.submodule_search_locations)[0], "include", "lammps"))')"
MPIINC="$("$PY" -c 'import sys, os; print(os.path.join(sys.prefix, "include"))')"
make -s -C "$HERE" ROOT="$ROOT" BUILDDIR="$BUILDDIR" LMPINC="$LMPINC" MPIINC="$MPIINC" >&2
echo "$BUILDDIR/shearcal_granular.so"
