#!/usr/bin/env bash
# The format and lint checks (run by scripts/test.sh, usable alone): clang-format on every tracked
# C++ file (the repo's .clang-format) and flake8 on every tracked Python file (its settings in
# .flake8). Every offending file and line is named; the exit status is 1 if any check fails.
#   scripts/lint.sh              every tracked C++ and Python file of the checkout
#   scripts/lint.sh FILE...      only these files (.cpp/.hpp/.h/.cc by clang-format, .py and
#                                files whose first line names python by flake8, others ignored)
# Fix a C++ file with `clang-format -i FILE`; a Python finding names its pycodestyle/pyflakes code.
set -uo pipefail
# Files named on the command line are relative to the caller's folder; the checks run from the
# top of the checkout, with its settings whichever folder a file is in.
args=()
for f in "$@"; do
  args+=("$(realpath -m -- "$f")")
done
cd "$(dirname "$0")/.."
top=$PWD

cxx=() py=()
classify() {
  case "$1" in
    *.cpp | *.hpp | *.h | *.cc) cxx+=("$1") ;;
    *.py) py+=("$1") ;;
    *) head -n 1 -- "$1" 2>/dev/null | grep -q '^#!.*python' && py+=("$1") ;;
  esac
}
if [ ${#args[@]} -gt 0 ]; then
  for f in "${args[@]}"; do
    if [ ! -f "$f" ]; then
      echo "lint: $f: no such file" >&2
      exit 2
    fi
    classify "$f"
  done
else
  # Tracked files only: build trees, scratch files and third-party checkouts are not ours.
  if ! git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    echo "lint: $top is not a git checkout: name the files to check (scripts/lint.sh FILE...)" >&2
    exit 2
  fi
  while IFS= read -r -d '' f; do
    [ -f "$f" ] && classify "$f"
  done < <(git ls-files -z)
fi

for tool in clang-format flake8; do
  if ! command -v "$tool" >/dev/null; then
    echo "lint: $tool is not installed (scripts/setup.sh installs it)" >&2
    exit 2
  fi
done

failed=0
if [ ${#cxx[@]} -gt 0 ]; then
  # --dry-run --Werror: one "FILE:LINE:COL: error: code should be clang-formatted" per place.
  if ! out=$(printf '%s\0' "${cxx[@]}" | xargs -0 clang-format --style="file:$top/.clang-format" --dry-run --Werror 2>&1)
  then
    # Only the located lines (the quoted source and its caret follow each of them).
    errors=$(grep ': error: ' <<<"$out" || printf '%s\n' "$out")
    sed 's/^/lint: clang-format: /' <<<"$errors"
    files=$(grep ': error: ' <<<"$errors" | cut -d: -f1 | sort -u | tr '\n' ' ')
    echo "lint: clang-format: $(grep -c ': error: ' <<<"$errors") places in ${files% }" \
      "(fix: clang-format -i FILE)"
    failed=1
  fi
fi
if [ ${#py[@]} -gt 0 ]; then
  # One "FILE:LINE:COL: CODE text" per finding.
  if ! out=$(flake8 --config "$top/.flake8" -- "${py[@]}" 2>&1); then
    sed 's/^/lint: flake8: /' <<<"$out"
    echo "lint: flake8: $(grep -c . <<<"$out") findings"
    failed=1
  fi
fi
echo "lint: ${#cxx[@]} C++ files (clang-format), ${#py[@]} Python files (flake8):" \
  "$([ $failed = 0 ] && echo clean || echo FAILED)"
exit $failed
