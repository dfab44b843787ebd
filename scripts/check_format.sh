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
bad=0
for f in $files; do
  if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
    echo "format_check: $f is not formatted (clang-format -i $f)"
    bad=$((bad + 1))
  fi
done
n=$(echo "$files" | wc -w)
if [ "$bad" -gt 0 ]; then
  echo "format_check: $bad of $n files need clang-format"
  exit 1
fi
echo "format_check: all $n files formatted ($(clang-format --version))"
