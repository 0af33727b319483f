#!/usr/bin/env bash
# Writes the warm engine states the shipped scenarios start from
# (their `initial_state:`): the engine on CAN (configs/engine_can.yaml) at
# 2500 rpm, part load, its inputs the stub ECU's part-load commands, run
# open loop until it settles (turbocharger speed within 0.1 %: ~12 s).
# Rerun it after a model or parameter change; tests/cli/test_states.py says
# when the shipped state is no longer what this makes.
#   tools/make_states.sh [OUT_DIR]   (default configs/states)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/configs/states}"
mkdir -p "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$root/build/hilsim" run "$root/configs/engine_can.yaml" --mode afap --duration 15 --set can.enabled=false \
  --set logging.enabled=false --out "$work" --save-state "$out/engine_2500rpm_part_load.json" > "$work.txt" \
  || { cat "$work.txt" >&2; rm -f "$work.txt"; exit 1; }
rm -f "$work.txt"
echo "wrote $out/engine_2500rpm_part_load.json"
