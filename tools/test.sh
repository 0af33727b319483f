#!/usr/bin/env bash
# Every test: C++ (GoogleTest through CTest), then Python (pytest): the host's
# tests, then the guest's (tests/guest, on a real vcan0 in the guest harness,
# tools/vcan_guest.sh). Exits non-zero if any test fails; the runners print
# their closing lines, and the time of each suite (setup and the build, C++,
# host pytest, each guest boot) is printed at the end.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
times=()
timed() {  # NAME COMMAND...: runs it, keeps its wall time for the table
  local name=$1 start=$EPOCHREALTIME rc=0
  shift
  "$@" || rc=$?
  times+=("$(awk -v n="$name" -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%-28s %8.1f s", n, b - a }')")
  return $rc
}
timed "setup and build" tools/setup.sh || exit 1
mkdir -p build
export HILSIM_TEST_TIMES="$root/build/test_times_guest.tsv"  # tests/guest/conftest.py: a line per guest boot
: > "$HILSIM_TEST_TIMES"
status=0
timed "C++ (ctest)" ctest --test-dir build --output-on-failure -j2 || status=1
# importlib mode and no "python -m": the source folder ecu_stub/ must not
# shadow the installed package of the same name.
timed "Python, host (pytest)" .venv/bin/pytest -q --import-mode=importlib --ignore=tests/guest tests || status=1
timed "Python, guest (pytest)" .venv/bin/pytest -q --import-mode=importlib tests/guest || status=1
echo
echo "Suite times (wall):"
printf '  %s\n' "${times[@]}"
echo "  of which each guest boot:"
while IFS=$'\t' read -r suite seconds guest; do
  printf '    %-26s %8.1f s  %s\n' "$suite" "$seconds" "$guest"
done < "$HILSIM_TEST_TIMES"
exit $status
