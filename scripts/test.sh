#!/usr/bin/env bash
# Builds hoi and runs every test (ctest), then the style checks (scripts/lint.sh: clang-format
# on every file, clang-tidy on the recently changed sources), then the daemon's integration
# tests under ThreadSanitizer, then the libFuzzer runs (scripts/fuzz.sh). Installs missing
# Debian packages first.
#   scripts/test.sh                  release preset (optimised, -Werror)
#   HOI_PRESET=dev scripts/test.sh   Debug + ASan/UBSan
#   HOI_TSAN=0                       skip the ThreadSanitizer run (release preset only)
#   HOI_FUZZ_SECONDS=N               seconds per fuzz target (default 15; 0 skips them)
#   HOI_LINT=0                       skip the style checks
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${HOI_PRESET:-release}"
bash scripts/setup.sh
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset"
ctest --preset "$preset"
if [ "${HOI_LINT:-1}" != 0 ]; then
  HOI_PRESET="$preset" bash scripts/lint.sh
fi
if [ "$preset" = release ] && [ "${HOI_TSAN:-1}" != 0 ]; then
  # The daemon and its clients under TSan; the offline tool (not what is checked here) is the
  # release build's, so it is not built a second time.
  cmake --preset tsan -DHOI_PREPROCESS_FOR_TESTS="$PWD/build/release/preprocess/hoi-preprocess" >/dev/null
  cmake --build --preset tsan --target server_daemon_test server_admin_test hoi-serverd hoi-rig hoi-sub \
    hoi-retarget hoi-ctl
  ctest --preset tsan -R '^(Daemon|Admin|Access)\.'
fi
if [ "${HOI_FUZZ_SECONDS:-15}" != 0 ]; then
  HOI_FUZZ_SECONDS="${HOI_FUZZ_SECONDS:-15}" bash scripts/fuzz.sh
fi
