#!/usr/bin/env bash
# The one command that passes all tests on a fresh Debian machine.
#
# It installs the system packages the tests need (with apt-get, when missing and when run as
# root), then builds and runs every test in release mode (the numerical tests simulate hundreds
# of walker steps; release keeps them at a few seconds).
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages needed by the tests: the software Vulkan driver (lavapipe) and Mesa's GL
# driver with EGL (llvmpipe: libegl1, libegl-mesa0, libgl1-mesa-dri) for the real rendering
# tests on two drivers, a virtual X server for the windowed tests, xdotool for their synthetic
# input and x11-apps for xwd (the window's pixels read back from the X server).
PACKAGES=(mesa-vulkan-drivers libvulkan1 libegl1 libegl-mesa0 libgl1-mesa-dri xvfb xauth xdotool
    x11-apps)

missing=()
for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ]; then
        echo "missing system packages: ${missing[*]} (run as root or install them)" >&2
        exit 1
    fi
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Mesa's device-select layer warns about XDG_RUNTIME_DIR on headless machines; it is not needed.
export NODEVICE_SELECT=1

cargo test --release --all-targets --locked
# The rendering and window tests again on the second driver, Mesa's GL (llvmpipe through EGL):
# both render profiles, the software profile's routes byte for byte, the real window.
WGPU_BACKEND=gl cargo test --release --locked --test it -- render:: window::
cargo test --release --doc --locked

# The Python package, as a user installs it: a fresh virtual environment, `pip install ./python`
# (pip fetches maturin and numpy from the registry and builds the bindings), pytest, and the
# examples, compared with the command line built above.
VENV=target/python-venv
rm -rf "$VENV"
python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet ./python pytest scipy cffconvert
ORBITSCOPE_BIN="$PWD/target/release/orbitscope" "$VENV/bin/python" -m pytest -q python/tests
# The citation file against the Citation File Format's schema.
"$VENV/bin/cffconvert" --validate -i CITATION.cff
