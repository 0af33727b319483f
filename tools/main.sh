#!/usr/bin/env bash
# The main job: set up, run the default configuration in real time, print
# its summary and deadline report, and plot its outputs.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
tools/setup.sh
config="${1:-configs/two_lags.yaml}"
out="runs/$(basename "${config%.yaml}")"
build/hilsim run "$config" --out "$out"
.venv/bin/ecu-stub plot "$out"
