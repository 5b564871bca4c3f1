#!/usr/bin/env bash
# Set everything up on a fresh Debian machine and run the default study (quick scale):
#   system packages (stock LIGGGHTS, Open MPI, compilers, gmsh's runtime libraries),
#   the Python environment (.venv, dependencies pinned in pyproject.toml),
#   the engine (LIGGGHTS built from Debian's source package with our models),
#   then `snakemake --cores N` (the `all` target).
# Usage: bash setup.sh [--no-run] [--bench]
#   --no-run: install and build only
#   --bench:  also the engine benchmarks' tools (benchmarks/bench_study_step.py,
#             profile_study_step.py): Debian's LAMMPS and linux-perf
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

run_main=1
bench=0
for arg in "$@"; do
    case "$arg" in
        --no-run) run_main=0 ;;
        --bench) bench=1 ;;
        *) echo "setup.sh: unknown option $arg (allowed: --no-run, --bench)" >&2; exit 2 ;;
    esac
done
cores="$(nproc)"

SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"

echo "== system packages"
$SUDO apt-get update -qq
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    build-essential cmake ccache xz-utils dpkg-dev \
    openmpi-bin libopenmpi-dev \
    liggghts \
    python3 python3-venv python3-dev \
    libglu1-mesa libgl1 libxrender1 libxcursor1 libxft2 libxinerama1 libxext6 libfontconfig1 \
    > /tmp/burrow-dem-apt.log 2>&1 || { tail -30 /tmp/burrow-dem-apt.log; exit 1; }
if [ "$bench" = 1 ]; then
    echo "== benchmark tools (Debian's LAMMPS, linux-perf)"
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends lammps linux-perf \
        >> /tmp/burrow-dem-apt.log 2>&1 || { tail -30 /tmp/burrow-dem-apt.log; exit 1; }
fi

echo "== python environment (.venv)"
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e .

echo "== engine (LIGGGHTS 3.8.0 + custom_models/; cached outside the clone)"
.venv/bin/snakemake --cores "$cores" engine

if [ "$run_main" = 1 ]; then
    echo "== the study at the quick scale (snakemake --cores $cores)"
    .venv/bin/snakemake --cores "$cores"
fi
