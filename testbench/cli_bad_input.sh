#!/usr/bin/env bash
# Bad command-line input: a non-zero exit and exactly one line on stderr naming the key.
set -u
bin=$1
fail=0
check() {  # expected-key args...
  local key=$1; shift
  local err rc
  err=$("$bin" "$@" 2>&1 >/dev/null); rc=$?
  local lines
  lines=$(printf '%s\n' "$err" | grep -c .)
  if [ "$rc" -eq 0 ] || [ "$lines" -ne 1 ] || [[ "$err" != *"$key"* ]]; then
    echo "FAIL: div2a $* -> rc $rc, stderr: $err"; fail=1
  else
    echo "ok: div2a $* -> $err"
  fi
}
check "p: must be a power of two" --p 3
check "clen: must be a power of two" --clen 48
check "sclen = clen / (p * ilv) must be at least 4" --clen 64 --p 16 --ilv 2
check "processor: must be from 0 to p-1" --vp-check --p 4 --proc 4
check "--rays: must be an integer" --rays abc
check "--volume: must be head, sphere, marschner-lobb, smooth or random" --volume cube
check "--out: the directory /nonexistent-dir does not exist" --clen 32 --p 1 --pixels 4 --out /nonexistent-dir/frame
check "unknown option '--frobnicate'" --frobnicate 1
check "--clen: needs a value" --clen
exit $fail
