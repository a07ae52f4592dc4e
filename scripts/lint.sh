#!/usr/bin/env bash
# The C++ style checks CI runs (.clang-format, .clang-tidy at the root; warnings are errors):
#   - clang-format --dry-run -Werror on every C++ file in git;
#   - clang-tidy on the C++ sources changed by the last HOI_LINT_COMMITS commits (default 15;
#     commits whose subject starts with "format:" only re-wrap lines and are skipped; `all`
#     checks every source: ~10 s a file here, too long for every CI run), with the compile
#     commands of build/$HOI_PRESET (default release: scripts/test.sh builds it first).
#   scripts/lint.sh                 both
#   scripts/lint.sh format          clang-format only (seconds; needs no build)
#   scripts/lint.sh fix             reformat every file in place
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-all}"
mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.cc' '*.hpp')

if [ "$mode" = fix ]; then
  clang-format -i "${files[@]}"
  exit 0
fi

echo "== clang-format: ${#files[@]} files"
clang-format --dry-run -Werror "${files[@]}"
[ "$mode" = format ] && exit 0

db="build/${HOI_PRESET:-release}"
[ -f "$db/compile_commands.json" ] || { echo "lint.sh: no $db/compile_commands.json (build first)" >&2; exit 1; }
commits="${HOI_LINT_COMMITS:-15}"
if [ "$commits" = all ]; then
  mapfile -t sources < <(git ls-files '*.cpp')
else
  mapfile -t sources < <(
    git log -n "$commits" --format='%H %s' | while read -r hash subject; do
      case "$subject" in format:*) continue ;; esac
      git diff-tree --no-commit-id --name-only -r "$hash" -- '*.cpp'
    done | sort -u)
fi
# Only translation units the build compiles (fuzz targets and the like are built elsewhere).
checked=()
for f in "${sources[@]}"; do
  [ -f "$f" ] || continue
  grep -q "\"file\": \"$PWD/$f\"" "$db/compile_commands.json" && checked+=("$f")
done
echo "== clang-tidy: ${#checked[@]} changed source(s)"
[ ${#checked[@]} -eq 0 ] && exit 0
printf '%s\n' "${checked[@]}" | xargs -P 2 -n 1 clang-tidy -p "$db" --quiet 2>&1 |
  grep -v -e '^[0-9]* warnings* generated' -e '^Suppressed [0-9]* warnings' -e 'Use -header-filter' \
    -e '^$' > build/lint-tidy.log || true
if grep -q -e 'error:' -e 'warning:' build/lint-tidy.log; then
  cat build/lint-tidy.log
  echo "lint.sh: clang-tidy found problems (above)" >&2
  exit 1
fi
echo "clang-tidy: clean"
