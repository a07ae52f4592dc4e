#!/usr/bin/env bash
# Builds hoi and runs every test (ctest), then the libFuzzer runs (scripts/fuzz.sh). Installs
# missing Debian packages first.
#   scripts/test.sh                  release preset (optimised, -Werror)
#   HOI_PRESET=dev scripts/test.sh   Debug + ASan/UBSan
#   HOI_FUZZ_SECONDS=N               seconds per fuzz target (default 15; 0 skips them)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${HOI_PRESET:-release}"
bash scripts/setup.sh
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset"
ctest --preset "$preset"
if [ "${HOI_FUZZ_SECONDS:-15}" != 0 ]; then
  HOI_FUZZ_SECONDS="${HOI_FUZZ_SECONDS:-15}" bash scripts/fuzz.sh
fi
