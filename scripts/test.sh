#!/usr/bin/env bash
# Builds hoi and runs every test (ctest). Installs missing Debian packages first.
#   scripts/test.sh            release preset (optimised, -Werror)
#   HOI_PRESET=dev scripts/test.sh   Debug + ASan/UBSan
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${HOI_PRESET:-release}"
bash scripts/setup.sh
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset"
ctest --preset "$preset"
