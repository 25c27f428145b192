#!/usr/bin/env bash
# Idempotent build of the granular/paper LAMMPS plugin; prints the .so path.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILDDIR="${SHEARCAL_PLUGIN_BUILDDIR:-$HERE/build}"
make -s -C "$HERE" ROOT="$ROOT" BUILDDIR="$BUILDDIR" >&2
echo "$BUILDDIR/shearcal_granular.so"
