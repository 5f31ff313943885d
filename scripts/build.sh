#!/usr/bin/env bash
# Configures and builds into build/ (or $DIV2A_BUILD_DIR). Extra arguments go to cmake, e.g.
# scripts/build.sh -DDIV2A_SANITIZE=ON with DIV2A_BUILD_DIR=build-asan.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${DIV2A_BUILD_DIR:-$root/build}
"$root/scripts/setup.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
