#!/usr/bin/env bash
# Every test: C++ (GoogleTest through CTest), then Python (pytest): the host's
# tests, then the guest's (tests/guest, on a real vcan0 in the guest harness,
# tools/vcan_guest.sh; two groups at once, see guest_suites). Exits non-zero if any test fails; the runners print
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
# The guest suites in two groups side by side where there are two CPUs: each
# boot is a guest of its own (User-Mode Linux runs on one CPU, with its own
# kernel, vcan0 and network), so the groups share nothing but the build's
# files, each writing its own folders. The first group is named; the second
# is every other guest test file, so that a new one runs without being listed.
guest_pytest() {  # GROUP FILES...: pytest on them, its output into build/guest_pytest_GROUP.log
  local group=$1
  shift
  .venv/bin/pytest -q --import-mode=importlib -p no:cacheprovider --basetemp="build/guest_pytest_$group" "$@" \
    > "build/guest_pytest_$group.log" 2>&1
}
guest_suites() {
  local first=(tests/guest/test_campaign_guest.py tests/guest/test_closed_loop_guest.py tests/guest/test_can_bridge_guest.py)
  local rest=() f rc=0
  for f in tests/guest/test_*.py; do [[ " ${first[*]} " == *" $f "* ]] || rest+=("$f"); done
  if (($(nproc) >= 2)); then
    guest_pytest a "${first[@]}" & local a=$!
    guest_pytest b "${rest[@]}" || rc=1
    wait $a || rc=1
  else
    guest_pytest a "${first[@]}" || rc=1
    guest_pytest b "${rest[@]}" || rc=1
  fi
  cat build/guest_pytest_a.log build/guest_pytest_b.log
  return $rc
}
timed "Python, guest (pytest)" guest_suites || status=1
echo
echo "Suite times (wall):"
printf '  %s\n' "${times[@]}"
echo "  of which each guest boot:"
while IFS=$'\t' read -r suite seconds guest; do
  printf '    %-26s %8.1f s  %s\n' "$suite" "$seconds" "$guest"
done < "$HILSIM_TEST_TIMES"
exit $status
