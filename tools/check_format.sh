#!/usr/bin/env bash
# Checks C++ formatting against .clang-format: the files given as arguments, or else the
# C++ files (.cpp .hpp .cuh .h) that the newest commit changed and that still exist
# (git diff-tree HEAD; files it only moved are left out).
# Exits 1 and lists the files that need formatting; clang-format -i FILE fixes one.
#   tools/check_format.sh                   # the files of HEAD
#   tools/check_format.sh a.cpp b.hpp       # these files
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v clang-format >/dev/null 2>&1; then
  echo "check_format: clang-format not found; install it (tools/install_deps.sh)" >&2
  exit 2
fi

files=()
if [ $# -gt 0 ]; then
  files=("$@")
else
  # status, path (a rename: status, old path, new path); a file moved unchanged (R100) is not
  # checked, so that moving an old file does not require reformatting it
  while IFS=$'\t' read -r status f moved_to; do
    [ "$status" = R100 ] && continue
    [ -n "$moved_to" ] && f=$moved_to
    case "$f" in
      *.cpp | *.hpp | *.cuh | *.h) if [ -f "$f" ]; then files+=("$f"); fi ;;
    esac
  done < <(git diff-tree --root --no-commit-id --name-status -M -r HEAD)
fi
if [ ${#files[@]} -eq 0 ]; then
  echo "check_format: no C++ files to check"
  exit 0
fi

bad=()
for f in "${files[@]}"; do
  if [ ! -f "$f" ]; then
    echo "check_format: $f: no such file" >&2
    exit 2
  fi
  if ! out=$(clang-format --dry-run --Werror "$f" 2>&1); then
    if [[ "$out" != *clang-format-violations* ]]; then  # not a formatting difference
      echo "check_format: clang-format failed on $f:" >&2
      echo "$out" >&2
      exit 2
    fi
    bad+=("$f")
  fi
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format: ${#bad[@]} of ${#files[@]} files need formatting (.clang-format):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "fix with: clang-format -i FILE (here: clang-format -i ${bad[*]})" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"
