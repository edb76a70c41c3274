#!/usr/bin/env bash
# Long run (not part of the test command): 10^6 gait steps and 10^4 offscreen frames of the
# live app, reporting the drift of the fixed point, the frame-time distribution and memory.
# Needs the same system packages as the tests (a Vulkan driver: lavapipe on CI machines).
set -euo pipefail
cd "$(dirname "$0")/.."
export NODEVICE_SELECT=1
cargo build --release --locked
./target/release/orbitscope soak --steps "${SOAK_STEPS:-1000000}" --frames "${SOAK_FRAMES:-10000}"
