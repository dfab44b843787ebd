#!/usr/bin/env bash
# Checks that every C++ source is formatted by the repository's .clang-format (run by ctest as
# format_check). Exits 77 (ctest: skipped) when clang-format is not installed.
set -u
cd "$(dirname "$0")/.."
if ! command -v clang-format >/dev/null 2>&1; then
  echo "format_check: clang-format not found: skipped (Debian: apt-get install clang-format)"
  exit 77
fi
files=$(git ls-files '*.cc' '*.h' 2>/dev/null || find . -path ./build -prune -o \( -name '*.cc' -o -name '*.h' \) -print)
# One clang-format process for every file (one per file took 35 s of the suite's time); the files
# it flags are read back from its diagnostics ("FILE:LINE:COL: error: code should be ...").
# shellcheck disable=SC2086
out=$(clang-format --dry-run --Werror $files 2>&1)
rc=$?
flagged=$(printf '%s\n' "$out" | sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
bad=0
for f in $flagged; do
  echo "format_check: $f is not formatted (clang-format -i $f)"
  bad=$((bad + 1))
done
if [ "$rc" -ne 0 ] && [ "$bad" -eq 0 ]; then
  echo "format_check: clang-format failed (exit $rc):"
  printf '%s\n' "$out" | head -20
  exit 1
fi
n=$(echo "$files" | wc -w)
if [ "$bad" -gt 0 ]; then
  echo "format_check: $bad of $n files need clang-format"
  exit 1
fi
echo "format_check: all $n files formatted ($(clang-format --version))"
