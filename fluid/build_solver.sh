#!/usr/bin/env bash
# Build the project's OpenFOAM solver (debrisInterFoam) against Debian's `openfoam` (ESI v1912).
#
# Debian ships OpenFOAM's binaries and libraries (/usr/bin, /usr/lib) but no headers and no wmake.
# Both come from the Debian source package of the same version:
#   1. a deb-src entry for bookworm main (own file, /etc/apt/sources.list.d/debrisflow-src.sources)
#   2. apt-get source --download-only openfoam          -> $CACHE/src
#   3. dpkg-source -x (unpack, Debian patches applied)  -> $CACHE/OpenFOAM-v1912
#   4. wmake's own tools (wmake/src/Allmake)
#   5. lnInclude header links for the source libraries the solver includes (not all of src/)
#   6. wmake the solver with FOAM_LIBBIN pointed at /usr/lib (Debian's libraries), install it at
#      $CACHE/bin/debrisInterFoam (python: fluid.solver_path()).
# Every step is skipped when already done; the solver is rebuilt only when the hash of its
# sources (fluid/solvers/debrisInterFoam) changes. Run as root on Debian 12.
# Env: DEBRISFLOW_CACHE (default /var/cache/debrisflow), WM_NCOMPPROCS (default 2, max 2 here).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
SOLVER_SRC="$HERE/solvers/debrisInterFoam"
CACHE="${DEBRISFLOW_CACHE:-/var/cache/debrisflow}"
export WM_NCOMPPROCS="${WM_NCOMPPROCS:-2}"
SRCLIST=/etc/apt/sources.list.d/debrisflow-src.sources
FOAM_TREE="$CACHE/OpenFOAM-v1912"
BUILD="$CACHE/build/debrisInterFoam"
BIN="$CACHE/bin/debrisInterFoam"
t_start=$(date +%s)
log() { echo "[build_solver $(( $(date +%s) - t_start ))s] $*"; }

mkdir -p "$CACHE/src" "$CACHE/bin" "$CACHE/build"

# 1. deb-src entry (same mirror as the deb entry of debian.sources)
if ! apt-cache showsrc openfoam 2>/dev/null | grep -q '^Package: openfoam'; then
  if [[ ! -f "$SRCLIST" ]]; then
    uri="$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)"
    uri="${uri:-http://deb.debian.org/debian}"
    cat > "$SRCLIST" <<SRC
Types: deb-src
URIs: $uri
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
    log "wrote $SRCLIST ($uri)"
  fi
  log "apt-get update (for the source index)"
  apt-get update -qq
else
  log "deb-src for openfoam known"
fi

# 2. fetch the source package of the installed version
ver="$(dpkg-query -W -f='${source:Version}' openfoam)"
upver="${ver#*:}"; upver="${upver%-*}"
if ! ls "$CACHE/src"/openfoam_"${upver}"*.dsc >/dev/null 2>&1; then
  log "apt-get source --download-only openfoam=$ver"
  (cd "$CACHE/src" && apt-get source --download-only -qq "openfoam=$ver")
else
  log "source package present"
fi

# 3. unpack (dpkg-source applies Debian's patches)
if [[ ! -f "$FOAM_TREE/.debrisflow-unpacked" ]]; then
  rm -rf "$FOAM_TREE"
  log "unpacking into $FOAM_TREE"
  dsc="$(ls "$CACHE/src"/openfoam_"${upver}"*.dsc | head -1)"
  dpkg-source --no-check -x "$dsc" "$FOAM_TREE" >/dev/null
  touch "$FOAM_TREE/.debrisflow-unpacked"
else
  log "source tree present"
fi

# The source tree's environment (wmake, WM_* variables). Its bashrc is not set -u clean.
foam_env() {
  set +eu
  export FOAM_INST_DIR="$CACHE"
  # shellcheck disable=SC1091
  source "$FOAM_TREE/etc/bashrc" WM_PROJECT_DIR="$FOAM_TREE" WM_MPLIB=SYSTEMOPENMPI >/dev/null 2>&1
  set -eu
  # Link against Debian's installed libraries, never build OpenFOAM's own.
  export FOAM_LIBBIN=/usr/lib FOAM_USER_LIBBIN=/usr/lib FOAM_SITE_LIBBIN=/usr/lib
  export FOAM_MPI=openmpi-system
}
foam_env
[[ -n "${WM_DIR:-}" && -d "$WM_DIR" ]] || { echo "build_solver: sourcing $FOAM_TREE/etc/bashrc failed" >&2; exit 1; }

# 4. wmake's tools
if [[ ! -x "$WM_PROJECT_DIR/platforms/tools/$WM_ARCH$WM_COMPILER/wmkdepend" ]]; then
  log "building wmake tools"
  (cd "$WM_DIR/src" && ./Allmake >/dev/null)
else
  log "wmake tools present"
fi

# 5. lnInclude links of the libraries the solver includes (see Make/options)
LNDIRS=(OpenFOAM OSspecific/POSIX finiteVolume meshTools
        transportModels/twoPhaseMixture transportModels/incompressible
        transportModels/interfaceProperties
        transportModels/immiscibleIncompressibleTwoPhaseMixture)
for d in "${LNDIRS[@]}"; do
  if [[ ! -d "$FOAM_SRC/$d/lnInclude" || ! -f "$FOAM_SRC/$d/lnInclude/.debrisflow-done" ]]; then
    log "lnInclude $d"
    wmakeLnInclude -u "$FOAM_SRC/$d" >/dev/null 2>&1
    touch "$FOAM_SRC/$d/lnInclude/.debrisflow-done"
  fi
done
log "lnInclude links present"

# 6. the solver: copy the tracked sources out of the tree (wmake writes Make/<arch> next to
#    them), build only when their hash changed.
hash="$(cd "$SOLVER_SRC" && find . -type f ! -path './Make/linux*' -print0 | LC_ALL=C sort -z \
        | xargs -0 sha256sum | sha256sum | cut -d' ' -f1)"
if [[ -x "$BIN" && -f "$BIN.sha256" && "$(cat "$BIN.sha256")" == "$hash" ]]; then
  log "solver up to date ($BIN)"
else
  log "compiling debrisInterFoam"
  rm -rf "$BUILD"; mkdir -p "$BUILD"
  (cd "$SOLVER_SRC" && tar --exclude='./Make/linux*' -cf - .) | (cd "$BUILD" && tar -xf -)
  export FOAM_APPBIN="$BUILD"
  (cd "$BUILD" && wmake 2>&1 | tee "$BUILD/wmake.log" | grep -E " error: |Error [0-9]" || true)
  if [[ ! -x "$BUILD/debrisInterFoam" ]]; then
    echo "build_solver: compilation failed, see $BUILD/wmake.log:" >&2
    tail -30 "$BUILD/wmake.log" >&2
    exit 1
  fi
  install -m 755 "$BUILD/debrisInterFoam" "$BIN.tmp" && mv -f "$BIN.tmp" "$BIN"
  echo "$hash" > "$BIN.sha256"
  log "installed $BIN"
fi
log "done"
