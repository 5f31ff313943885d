#!/usr/bin/env bash
# The test command: installs what is missing, builds, and runs every test with CTest.
# In CI (CI=true), or with DIV2A_SANITIZERS=1, the whole suite runs a second time built with
# AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/; about 6 minutes on 2 cores).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${DIV2A_BUILD_DIR:-$root/build}
"$root/scripts/build.sh" "$@"
(cd "$build" && ctest -j "$(nproc)" --output-on-failure)
if [ "${CI:-}" = "true" ] || [ "${DIV2A_SANITIZERS:-0}" = "1" ]; then
  echo "test.sh: the suite again under AddressSanitizer and UndefinedBehaviorSanitizer" >&2
  DIV2A_BUILD_DIR="$root/build-asan" "$root/scripts/build.sh" -DDIV2A_SANITIZE=ON -DDIV2A_BUILD_BENCH=OFF
  (cd "$root/build-asan" && ctest -j "$(nproc)" --output-on-failure)
fi
