#!/usr/bin/env bash
# Installs every Debian package that hoi's build, tests, benchmarks and tools need, and the
# web viewer's npm packages (clients/web: `npm ci` from its package-lock.json; CMake's hoi-web
# target then builds the viewer with vite into build/<preset>/server/web, where hoi-serverd
# finds it). Idempotent: packages already present are skipped; `apt-get update` runs only when
# something is missing; `npm ci` only when node_modules is missing or older than the lock
# file. Needs root (or sudo) when it has something to install.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev
  libtet1.5-dev
  libopenmesh-dev
  libceres-dev
  libsuitesparse-dev
  libboost-dev libboost-system-dev
  libprotobuf-dev protobuf-compiler
  libspdlog-dev libfmt-dev
  libyaml-cpp-dev
  libcli11-dev
  libassimp-dev
  libssl-dev
  liblo-dev liblo-tools
  libgtest-dev libgmock-dev
  libbenchmark-dev
  python3 python3-protobuf python3-numpy python3-yaml python3-matplotlib
  curl prometheus procps openssl
  clang-14 libclang-rt-14-dev clang-format clang-tidy
  chromium
)
# The viewer's build needs node >= 20.19 (vite); this machine kind ships it. Debian's own
# nodejs is older, so it is only a fallback when node is missing altogether.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then packages+=(nodejs npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
  echo "setup: packages done"
fi

# The viewer's npm packages (three, protobufjs; vite, playwright-core, pngjs and iwer — the
# WebXR emulator web.ar injects into the page — for the build and its tests). playwright-core
# never downloads a browser: the tests drive /usr/bin/chromium.
web=clients/web
if [ "$web/node_modules/.package-lock.json" -nt "$web/package-lock.json" ]; then
  echo "setup: $web/node_modules up to date"
else
  echo "setup: npm ci in $web"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
fi
