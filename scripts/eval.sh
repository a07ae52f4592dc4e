#!/usr/bin/env bash
# The evaluation (docs/evaluation.md): the eval/ Python package runs scenario files through
# hoi-preprocess and hoi-retarget and writes eval/<scenario>/ (report.md, metrics.json, plots, key frames).
#
#   scripts/eval.sh --all                      every eval/scenarios/*.yaml + the ground-truth
#                                              comparisons, then eval/index.md
#   scripts/eval.sh eval/scenarios/x.yaml ...  the given scenarios
#   scripts/eval.sh groundtruth --clip-a A.bvh --seat-a H|auto --clip-b B.bvh --seat-b H|auto [--name N]
#   scripts/eval.sh seats [--seats chairA,chairD] the seat matrix: CMU 143_18 on each real seat,
#                                              retargeted onto every other, judged on the raw target
#   scripts/eval.sh clean-real                 `clean` on every real object mesh, judged on the raw
#                                              mesh (CI runs a subset: preprocess_clean_real)
#
# Options (before the rest): --out DIR (default eval/). Environment: HOI_BIN (build tree with
# hoi-preprocess and hoi-retarget; default build/release, built here unless HOI_EVAL_NO_BUILD=1),
# HOI_DATA (real data, default ../shared/data; scenarios that need it are skipped without it).
set -euo pipefail
cd "$(dirname "$0")/.."
out_args=()
if [[ "${1:-}" == "--out" ]]; then out_args=(--out "$2"); shift 2; fi
if [[ $# -eq 0 ]]; then
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
py=/usr/bin/python3  # Debian's interpreter: the packages below are Debian's
if ! "$py" -c 'import numpy, yaml, matplotlib' 2>/dev/null; then bash scripts/setup.sh; fi
if [[ -z "${HOI_BIN:-}" && -z "${HOI_EVAL_NO_BUILD:-}" ]]; then
  cmake --preset release >/dev/null
  cmake --build --preset release --target hoi-preprocess hoi-retarget
fi
case "$1" in
  --all) shift; exec "$py" -m eval "${out_args[@]}" all "$@" ;;
  groundtruth) shift; exec "$py" -m eval "${out_args[@]}" groundtruth "$@" ;;
  seats) shift; exec "$py" -m eval "${out_args[@]}" seats "$@" ;;
  clean-real) HOI_REAL_FULL=1 exec bash tests/preprocess/clean_real_test.sh "${HOI_BIN:-build/release}/preprocess/hoi-preprocess" \
                "${HOI_DATA:-../shared/data}" ;;
  *) exec "$py" -m eval "${out_args[@]}" run "$@" ;;
esac
