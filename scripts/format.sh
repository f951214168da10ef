#!/usr/bin/env bash
# Formats the tracked C++ sources with clang-format and the repository's
# .clang-format. `scripts/format.sh --check` changes nothing and exits 1 if a
# file would change (listing it). Extra arguments restrict it to those files.
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
if [[ "${1:-}" == "--check" ]]; then check=1; shift; fi
command -v clang-format >/dev/null || { echo "format.sh: clang-format is not installed (apt-get install clang-format)" >&2; exit 2; }
if [[ $# -gt 0 ]]; then files=("$@"); else mapfile -t files < <(git ls-files '*.cpp' '*.hpp'); fi
if [[ $check -eq 0 ]]; then
  clang-format -i --style=file "${files[@]}"
  exit 0
fi
status=0
for f in "${files[@]}"; do
  if ! clang-format --style=file "$f" | cmp -s - "$f"; then echo "would reformat: $f"; status=1; fi
done
exit $status
