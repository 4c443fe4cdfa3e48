#!/usr/bin/env bash
# Every C++ file of the source tree $1 is as clang-format writes it (.clang-format: Google style,
# 110 columns). Names the files that are not, and how to mend them.
set -euo pipefail
root="$1"
if ! command -v clang-format >/dev/null; then
  echo "clang-format is not installed (launch_scripts/setup.sh installs it with apt)" >&2
  exit 1
fi
cd "$root"
mapfile -t files < <(find cmake common components tools tests benchmarks ros2 -type f \
                       \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) | sort)
if ((${#files[@]} < 100)); then
  echo "found only ${#files[@]} C++ files under $root: is it the source tree?" >&2
  exit 1
fi
if ! out="$(clang-format --dry-run --Werror "${files[@]}" 2>&1)"; then
  echo "not clang-format clean; mend with: clang-format -i <file>" >&2
  grep -oE '^[^:]+\.(cpp|hpp|h):[0-9]+' <<<"$out" | sort -u -t: -k1,1 | sed 's/^/  /' >&2
  exit 1
fi
echo "${#files[@]} C++ files are clang-format clean ($(clang-format --version))"
