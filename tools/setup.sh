#!/usr/bin/env bash
# One-time, idempotent machine setup (Debian 12, root). Each step is skipped when done.
#   - Debian packages: YADE, OpenFOAM, and YADE's Python (numpy, h5py, matplotlib, pytest and
#     pytest-xdist, which runs the suite on both cores);
#     Dask (python3-distributed) and Slurm (slurm-wlm) for studies.runner's executors and their tests
#   - a .pth file so /usr/bin/python3 (hence yade, yade-batch) imports this checkout
#   - OpenFOAM v1912 headers + wmake from `apt-get source openfoam`, then the project's solver
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CACHE="${DEBRISFLOW_CACHE:-/var/cache/debrisflow}"
PKGS=(yade openfoam python3-numpy python3-h5py python3-matplotlib python3-pytest
      python3-pytest-xdist
      python3-scipy dpkg-dev flex bison make g++ libopenmpi-dev openmpi-bin zlib1g-dev
      python3-distributed slurm-wlm)
export DEBIAN_FRONTEND=noninteractive

log() { echo "[setup] $*"; }

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  log "installing Debian packages: ${missing[*]}"
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  log "Debian packages present"
fi

# YADE's interpreter must see the project and YADE's own modules.
SITE=/usr/lib/python3/dist-packages
PTH="$SITE/debrisflow.pth"
want="$REPO
/usr/lib/x86_64-linux-gnu/yade-double/py"
if [[ ! -f "$PTH" || "$(cat "$PTH")" != "$want" ]]; then
  printf '%s\n' "$want" > "$PTH"; log "wrote $PTH -> $REPO"
fi

bash "$REPO/fluid/build_solver.sh"
