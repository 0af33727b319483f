#!/usr/bin/env bash
# One-step, idempotent set-up: Debian packages, the project venv, the build.
# Called by tools/main.sh and tools/test.sh; quiet and quick when nothing is
# missing. Needs root (or sudo) only when packages are missing.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

# Everything the build, the tests and the qemu guest harness use
# (../shared/docs/test-environment.md lists why each is here).
packages=(
  build-essential cmake ninja-build pkg-config git
  libsundials-dev libeigen3-dev liblcm-dev liblcm-bin libglib2.0-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev
  can-utils rt-tests iproute2 cpio qemu-system-x86 linux-image-amd64 busybox-static
  python3 python3-venv
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The venv is rebuilt when the pinned requirements or the package metadata change.
stamp=".venv/.hilsim-requirements.sha256"
want="$(cat requirements.lock ecu_stub/pyproject.toml | sha256sum | cut -d' ' -f1)"
if [[ ! -x .venv/bin/python || "$(cat "$stamp" 2>/dev/null)" != "$want" ]]; then
  echo "setup: creating the Python venv (.venv) from requirements.lock"
  rm -rf .venv
  python3 -m venv .venv
  log=.venv/setup.log
  if ! { .venv/bin/python -m pip install --upgrade pip &&
         .venv/bin/python -m pip install -r requirements.lock &&
         .venv/bin/python -m pip install --no-deps -e ./ecu_stub; } >"$log" 2>&1; then
    cat "$log" >&2
    echo "setup: pip failed (log above, also in $log)" >&2
    exit 1
  fi
  echo "$want" > "$stamp"
fi

# Configure once; afterwards ninja rebuilds only what changed.
if [[ ! -f build/build.ninja ]]; then
  cmake -S . -B build -G Ninja -DBUILD_TESTING=ON >/dev/null
fi
cmake --build build -- --quiet 2>&1 | grep -v '^ninja: no work to do' || true
[[ ${PIPESTATUS[0]} -eq 0 ]]
