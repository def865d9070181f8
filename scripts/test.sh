#!/usr/bin/env bash
# The whole cablespace test suite: unit tests, physics and workspace checks,
# the GPU backend against the CPU reference, exports read by independent
# readers, batches, the command-line tests, and a study run on a real
# (local) Slurm cluster.
# Extra arguments go to `cargo test`.
#
# The GPU tests need a Vulkan adapter. Without a GPU, Mesa's software
# adapter lavapipe serves; when its packages are missing and we are root
# (CI), they are installed here. The GPU tests fail, never skip, without one.
set -euo pipefail
cd "$(dirname "$0")/.."

# ensure_packages WHAT WHY PACKAGE...: install the missing Debian packages
# when root (CI); otherwise warn that WHY.
ensure_packages() {
  local what=$1 why=$2
  shift 2
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "installing $what: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "warning: ${missing[*]} not installed and not root: $why" >&2
  fi
}

ensure_packages "the software Vulkan driver" "the GPU tests will fail unless another Vulkan driver is present" \
  mesa-vulkan-drivers libvulkan1

# The HTML pages are checked in headless Chromium (tests/browser.rs). It
# brings its own SwiftShader for WebGL and needs no display; the font is
# what text renders in (fontconfig would pick one anyway; named to be sure).
ensure_packages "headless Chromium for the page checks" "the browser tests will fail" chromium fonts-dejavu-core
# The binary, not /usr/bin/chromium: that wrapper adds desktop flags
# (extensions, GPU rasterization) from /etc/chromium.d.
export CABLESPACE_CHROMIUM="${CABLESPACE_CHROMIUM:-/usr/lib/chromium/chromium}"

# Quieten Mesa's device-select layer ("XDG_RUNTIME_DIR is invalid").
export NODEVICE_SELECT=1

# Independent readers for the export tests (numpy, pynrrd, VTK; trimesh and
# numpy-stl for the 3-D models), in a virtual environment under target/
# (created once, ~20 s).
venv=target/test-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import numpy, nrrd, vtk, trimesh, stl, scipy" 2>/dev/null; then
  if ! python3 -m venv --help >/dev/null 2>&1 || ! python3 -c "import ensurepip" 2>/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
      echo "installing python3-venv for the export tests"
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3-venv python3-pip >/dev/null
    fi
  fi
  echo "creating $venv with numpy, pynrrd, vtk, trimesh, numpy-stl (export readers) and scipy (m-cable checks)"
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check "numpy>=1.24,<3" "pynrrd==1.1.3" "vtk==9.7.2" "trimesh==5.2.5" "numpy-stl==4.1.4" "scipy>=1.11,<2"
fi
export CABLESPACE_PYTHON="$PWD/$venv/bin/python"

# Lints first: clippy clean is part of passing.
cargo clippy --release --all-targets -- -D warnings

# One optimised build serves the library, the binary and every test.
cargo test --release --no-fail-fast "$@"

# A real single-node Slurm cluster runs a study as a job array (root: it
# installs slurmd, slurmctld, slurm-client and munge when missing).
scripts/slurm/test-slurm.sh
