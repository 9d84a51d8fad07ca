#!/usr/bin/env bash
# The sizes ARCHITECTURE.md holds the tree to ("Rules"): outside tests/, no source file over
# 600 lines and no function over 100 (a function's lines from its name to its closing brace,
# as universal-ctags counts them; lambdas count with the function they are written in).
# Usage: bash tests/check_sizes.sh SOURCE_DIR   (exit 1 naming every file and function over)
set -euo pipefail
src="${1:?usage: check_sizes.sh SOURCE_DIR}"
cd "$src"
command -v ctags >/dev/null || { echo "check_sizes: universal-ctags is needed (scripts/install_deps.sh installs it)" >&2; exit 1; }
max_file=600
max_function=100
mapfile -t files < <(find core io sim perception experiments tools benchmarks \
  \( -name '*.cc' -o -name '*.h' \) -type f 2>/dev/null | sort)
status=0
for f in "${files[@]}"; do
  n=$(wc -l < "$f")
  if [ "$n" -gt "$max_file" ]; then
    echo "$f: $n lines (at most $max_file outside tests: give each concept its own file)"
    status=1
  fi
done
long=$(ctags --languages=C++ --kinds-C++=f --fields=+ne -x --_xformat='%{line} %{end} %F %N' \
         "${files[@]}" | awk -v max="$max_function" \
         '$2 > 0 && $2 - $1 + 1 > max { print "  " $3 ":" $1 " " $4 " (" $2 - $1 + 1 " lines)" }')
if [ -n "$long" ]; then
  echo "functions over $max_function lines (split them into named steps):"
  echo "$long"
  status=1
fi
[ "$status" -eq 0 ] && echo "check_sizes: ${#files[@]} files within $max_file lines, every function within $max_function"
exit "$status"
