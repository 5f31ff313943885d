#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the default scenario.
# Until the machine model exists: the golden voxel processor of image processor 0 of the paper's
# machine (256^3, p = 16) on a generated sphere. Arguments go to div2a (see div2a --help).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${DIV2A_BUILD_DIR:-$root/build}
"$root/scripts/build.sh" >&2
exec "$build/div2a" "$@"
