#!/usr/bin/env bash
# Build LIGGGHTS 3.8.0 (Debian's source package) with the project's models.
#
#   custom_models/build_engine.sh OUTPUT_BINARY
#
# The binary is cached outside the clone, under a key made of the content of
# custom_models/ and the build flags, so that a rebuild happens only when a
# model (or this script) changes. Environment:
#   BURROW_ENGINE_CACHE  cache root (default /var/cache/burrow-dem/engine)
#   BURROW_BUILD_JOBS    parallel compile jobs (default: nproc)
#   BURROW_ENGINE_CXXFLAGS  optimisation flags instead of the default -O2 -funroll-loops
#                        -fstrict-aliasing (docs/engine/profile.md: -O3 -march=native
#                        measured no faster on the study step)
set -euo pipefail

out="${1:?usage: build_engine.sh OUTPUT_BINARY}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cache="${BURROW_ENGINE_CACHE:-/var/cache/burrow-dem/engine}"
jobs="${BURROW_BUILD_JOBS:-$(nproc)}"
cxxflags="${BURROW_ENGINE_CXXFLAGS:--O2 -funroll-loops -fstrict-aliasing} -std=c++11 -Wno-literal-suffix -Wno-deprecated-declarations"
orig="liggghts_3.8.0+repack1.orig.tar.xz"

# -march=native (BURROW_ENGINE_CXXFLAGS): the binary is built where it runs; the key
# then holds the target the compiler resolves it to, so a shared cache never serves
# it to another processor
native=""
case "$cxxflags" in *-march=native*)
    native="$(g++ -march=native -Q --help=target 2>/dev/null | grep -E '^ +-march=' | tr -s ' \t' ' ' || true)" ;;
esac
key="$( (cd "$here" && find src patches style_contact_model_user.whitelist build_engine.sh -type f -print0 \
          | sort -z | xargs -0 sha256sum; echo "$cxxflags"; echo "$native") | sha256sum | cut -c1-16)"
bin="$cache/$key/liggghts"

log() { echo "[engine] $*"; }

if [ -x "$bin" ] && grep -q "pfc/linear" <<<"$("$bin" -h 2>/dev/null || true)"; then
    log "cached engine $key found"
else
    mkdir -p "$cache/src"
    if [ ! -s "$cache/src/$orig" ]; then
        log "fetching the LIGGGHTS source package"
        # a deb-src entry derived from the machine's own Debian sources
        srcfile=/etc/apt/sources.list.d/burrow-dem-src.sources
        if [ -f /etc/apt/sources.list.d/debian.sources ]; then
            sed 's/^Types: deb$/Types: deb-src/' /etc/apt/sources.list.d/debian.sources > "$srcfile"
        elif [ -f /etc/apt/sources.list ]; then
            grep '^deb ' /etc/apt/sources.list | sed 's/^deb /deb-src /' > /etc/apt/sources.list.d/burrow-dem-src.list
        fi
        apt-get update -qq
        # the Debian packaging tarball may be missing; the orig tarball is all we need
        (cd "$cache/src" && apt-get source --download-only liggghts) || true
        [ -s "$cache/src/$orig" ] || { echo "ERROR: could not download $orig" >&2; exit 1; }
    fi

    work="$(mktemp -d "${TMPDIR:-/tmp}/burrow-engine.XXXXXX")"
    trap 'rm -rf "$work"' EXIT
    log "unpacking into $work"
    tar -xf "$cache/src/$orig" -C "$work"
    src="$work/LIGGGHTS-PUBLIC-3.8.0/src"

    log "applying the fixes gcc 12 needs"
    # int_to_string: static_cast of a temporary ostringstream is ill-formed
    python3 - "$src/utils.h" <<'PY'
import sys, re
p = sys.argv[1]; s = open(p).read()
old = "return static_cast< std::ostringstream & >(( std::ostringstream() << std::dec << a ) ).str();"
assert old in s, "utils.h: int_to_string not as expected"
s = s.replace(old, "std::ostringstream oss; oss << std::dec << a; return oss.str();")
open(p, "w").write(s)
PY
    # finish.cpp: 'numneigh > 0' compares a pointer with 0; the count is inum
    sed -i 's/if (neighbor->lists\[m\]->numneigh > 0) {/if (neighbor->lists[m]->inum > 0) {/' "$src/finish.cpp"
    grep -q 'lists\[m\]->inum > 0' "$src/finish.cpp"
    # VTK-only sources that are not guarded by LAMMPS_VTK (we build without VTK)
    rm -f "$src"/dump_mesh_vtk.* "$src"/dump_decomposition_vtk.* "$src"/dump_euler_vtk.*

    log "adding the project's models"
    cp "$here"/src/* "$src/"
    for p in "$here"/patches/*.sh; do sh "$p" "$src"; done
    cp "$here/style_contact_model_user.whitelist" "$src/"

    log "compiling with $jobs jobs (about 10 minutes on 2 cores from scratch)"
    launcher=()
    if command -v ccache >/dev/null 2>&1; then
        export CCACHE_DIR="${CCACHE_DIR:-$cache/ccache}"
        export CCACHE_BASEDIR="$work" CCACHE_NOHASHDIR=1
        launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
    fi
    mkdir -p "$work/build"
    (cd "$work/build" && cmake "$src" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="$cxxflags" \
        -DCMAKE_DISABLE_FIND_PACKAGE_VTK=ON -DCMAKE_DISABLE_FIND_PACKAGE_JPEG=ON \
        -DCMAKE_CXX_COMPILER=mpicxx -DCMAKE_C_COMPILER=mpicc "${launcher[@]}" > cmake.log 2>&1) \
        || { cat "$work/build/cmake.log"; exit 1; }
    make -C "$work/build" -j"$jobs" liggghts_bin 2>&1 | grep -E "error|Error|\[ *[0-9]+0%\]" || true
    [ -x "$work/build/liggghts" ] || { echo "ERROR: the LIGGGHTS build failed" >&2; make -C "$work/build" liggghts_bin 2>&1 | tail -40; exit 1; }
    styles="$("$work/build/liggghts" -h || true)"
    for style in pfc/linear damping/local; do
        grep -q "$style" <<<"$styles" || { echo "ERROR: $style missing from the built engine" >&2; exit 1; }
    done
    mkdir -p "$cache/$key"
    cp "$work/build/liggghts" "$bin.tmp" && mv "$bin.tmp" "$bin"
    log "engine $key built"
fi

mkdir -p "$(dirname "$out")"
cp "$bin" "$out.tmp" && mv "$out.tmp" "$out"
log "installed $out"
