#!/usr/bin/env bash
# scripts/sanitizer-reports: a log of LeakSanitizer register notices only is no finding (the CI
# failure of stop 21); a leak, an ASan error, a UBSan report, an empty log and a notice beside a
# leak are findings.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf '==30269==Unable to get registers from thread 30155.\n==30269==Unable to get registers from thread 30164.\n' >"$dir/asan.30155"
printf '==7==Unable to get registers from thread 8.\n\n=================================================================\n==7==ERROR: LeakSanitizer: detected memory leaks\n' >"$dir/asan.7"
printf '==9==ERROR: AddressSanitizer: heap-buffer-overflow on address 0x602000000011\n' >"$dir/asan.9"
printf 'core/src/x.cpp:3:5: runtime error: signed integer overflow\n' >"$dir/ubsan.11"
: >"$dir/asan.12"
out=$("$root/scripts/sanitizer-reports" "$dir" 2>"$dir.err")
expected=$(printf '%s\n' "$dir/asan.12" "$dir/asan.7" "$dir/asan.9" "$dir/ubsan.11")
if [ "$out" != "$expected" ]; then
  echo "listed:"; echo "$out"; echo "expected:"; echo "$expected"; exit 1
fi
grep -q "asan.30155: LeakSanitizer notice only (2 threads" "$dir.err" || { cat "$dir.err"; exit 1; }
rm -f "$dir.err"
# Notices only: nothing listed.
rm "$dir"/asan.7 "$dir"/asan.9 "$dir"/ubsan.11 "$dir"/asan.12
[ -z "$("$root/scripts/sanitizer-reports" "$dir" 2>/dev/null)" ] || exit 1
# Not a directory: a usage error.
if "$root/scripts/sanitizer-reports" "$dir/none" 2>/dev/null; then exit 1; fi
echo "sanitizer-reports: all cases as expected"
