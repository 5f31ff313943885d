#!/usr/bin/env bash
# Fuzzes the scenario parser and the volume readers with libFuzzer (fuzz/README.md): builds fuzz/
# into build-fuzz/ with clang, replays fuzz/regressions/<target>/, then runs each target for
# DIV2A_FUZZ_SECONDS (default 60) on a copy of its seed corpus (the committed corpus never grows).
# Exits non-zero if any target crashed, leaked, timed out or went over 2 GB; the input that did it
# is kept as build-fuzz/crashes/<target>/crash-*, the log as build-fuzz/logs/<target>.log.
# Usage: scripts/fuzz.sh [TARGET...]   (default: fuzz_scenario fuzz_nifti fuzz_raw)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${DIV2A_FUZZ_BUILD_DIR:-$root/build-fuzz}
seconds=${DIV2A_FUZZ_SECONDS:-60}
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: DIV2A_FUZZ_SECONDS must be a whole number of seconds (got '$seconds')" >&2; exit 2; }
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_scenario fuzz_nifti fuzz_raw)
for t in "${targets[@]}"; do
  [ -f "$root/fuzz/$t.cpp" ] || { echo "fuzz.sh: no target '$t' (fuzz/$t.cpp)" >&2; exit 2; }
done

# The project's packages (cmake, SystemC headers, nlohmann-json, zlib), then clang with libFuzzer:
# only this script needs clang. Debian's clang merely recommends the libFuzzer runtime
# (libclang-rt-dev), so it is named too.
"$root/scripts/setup.sh"
libfuzzer_works() {
  command -v clang++ >/dev/null 2>&1 || return 1
  local dir rc=0
  dir=$(mktemp -d)
  printf '#include <cstddef>\n#include <cstdint>\nextern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n' >"$dir/t.cpp"
  clang++ -fsanitize=fuzzer,address,undefined "$dir/t.cpp" -o "$dir/t" >/dev/null 2>&1 && "$dir/t" -runs=1 >/dev/null 2>&1 || rc=1
  rm -rf "$dir"
  return $rc
}
if ! libfuzzer_works; then
  missing=()
  for p in clang libclang-rt-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "fuzz.sh: installing ${missing[*]}" >&2
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
  fi
  libfuzzer_works || { echo "fuzz.sh: clang++ -fsanitize=fuzzer does not build and run a test program" >&2; exit 1; }
fi

cmake -S "$root/fuzz" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j 2 --target "${targets[@]}" >/dev/null

# Every run gets its own copies; a crash found before is replayed first. The targets' temporary
# input files go to build-fuzz/tmp/ (a crash leaves its file behind).
failed=0
mkdir -p "$build/logs" "$build/tmp"
export TMPDIR="$build/tmp"
for t in "${targets[@]}"; do
  log="$build/logs/$t.log"
  crashes="$build/crashes/$t"
  corpus="$build/corpus/$t"
  rm -rf "$corpus" && mkdir -p "$crashes" "$(dirname "$corpus")"
  cp -r "$root/fuzz/corpus/$t" "$corpus"
  options=(-rss_limit_mb=2048 -timeout=10 -artifact_prefix="$crashes/" -print_final_stats=1)
  [ -f "$root/fuzz/$t.dict" ] && options+=(-dict="$root/fuzz/$t.dict")
  : >"$log"
  regressions=()
  if [ -d "$root/fuzz/regressions/$t" ]; then
    mapfile -t regressions < <(find "$root/fuzz/regressions/$t" -type f ! -name '*.md' | sort)
  fi
  if [ ${#regressions[@]} -gt 0 ] && ! "$build/$t" "${options[@]}" "${regressions[@]}" >>"$log" 2>&1; then
    echo "fuzz.sh: $t: FAILED on a regression input in fuzz/regressions/$t/ (log: $log)" >&2
    grep -E "^(==[0-9]+==ERROR|SUMMARY|Running:|div2a fuzz:)" "$log" | tail -n 5 >&2 || true
    failed=1
    continue
  fi
  status=0
  "$build/$t" "${options[@]}" -max_total_time="$seconds" "$corpus" >>"$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  if [ $status -eq 0 ]; then
    echo "fuzz.sh: $t: ${execs:-?} executions in $seconds s, ${#regressions[@]} regression inputs, no crash"
  else
    echo "fuzz.sh: $t: CRASH (exit $status) after ${execs:-?} executions; input in $crashes/, log: $log" >&2
    grep -E "^(==[0-9]+==ERROR|SUMMARY|div2a fuzz:|  what\(\))" "$log" | tail -n 5 >&2 || true
    failed=1
  fi
done
exit $failed
