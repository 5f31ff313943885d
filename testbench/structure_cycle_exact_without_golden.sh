#!/usr/bin/env bash
# The cycle-exact voxel processor never calls the golden reference (the guide's standard; the
# loosely-timed evaluation in models/voxel_processor/loosely_timed/ may, and says so): no source
# outside that folder includes a golden header or names the golden namespace, and only the
# loosely-timed library links div2a_golden (CMakeLists.txt).
set -euo pipefail
root=${1:?source directory}
bad=$(grep -rnE '#include +"golden/|golden::' "$root/models/voxel_processor" --include='*.cpp' --include='*.hpp' |
      grep -v "^$root/models/voxel_processor/loosely_timed/" || true)
if [ -n "$bad" ]; then
  echo "the cycle-exact voxel processor uses the golden reference:" >&2
  echo "$bad" >&2
  exit 1
fi
links=$(grep -nE 'target_link_libraries\((div2a_voxel_processor|div2a_vp_loosely_timed) ' "$root/CMakeLists.txt")
echo "$links" | grep -q 'div2a_vp_loosely_timed PUBLIC div2a_golden' || { echo "div2a_vp_loosely_timed no longer links div2a_golden: update this test" >&2; exit 1; }
if echo "$links" | grep 'div2a_voxel_processor ' | grep -q 'div2a_golden'; then
  echo "div2a_voxel_processor links div2a_golden itself" >&2
  exit 1
fi
echo "cycle-exact voxel processor: no golden header, name or link outside loosely_timed/"
