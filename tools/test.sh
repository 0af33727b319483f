#!/usr/bin/env bash
# Every test: C++ (GoogleTest through CTest), then Python (pytest).
# Exits non-zero if any test fails; both runners print their closing lines.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
tools/setup.sh || exit 1
status=0
ctest --test-dir build --output-on-failure -j2 || status=1
# importlib mode and no "python -m": the source folder ecu_stub/ must not
# shadow the installed package of the same name.
.venv/bin/pytest -q --import-mode=importlib tests || status=1
exit $status
