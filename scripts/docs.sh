#!/usr/bin/env bash
# Writes the generated docs again from the binary: docs/reference.md (every command's --help).
# The test that checks it (tests/it/cli_reference.rs) fails when it is stale; this runs that
# test in its writing mode. Not part of the test command.
set -euo pipefail
cd "$(dirname "$0")/.."
ORBITSCOPE_UPDATE_DOCS=1 cargo test --release --locked --test it -- cli_reference
git --no-pager diff --stat -- docs/reference.md
