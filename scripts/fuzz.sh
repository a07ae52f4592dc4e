#!/usr/bin/env bash
# libFuzzer runs of every fuzz target (tests/fuzz), instrumented with ASan and UBSan, each for
# a bounded time, starting from the checked-in seed corpora (tests/fuzz/corpus/<target>/).
# Anything found is kept in build/fuzz/findings/<target>/ and fails the run; add the input to
# the target's corpus (and a regression test) once fixed.
#   scripts/fuzz.sh                 every target, HOI_FUZZ_SECONDS (default 20) each
#   scripts/fuzz.sh fuzz_admin ...  only these
# Needs clang-14 and libFuzzer (Debian: clang-14, libclang-rt-14-dev; scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${HOI_FUZZ_SECONDS:-20}"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(fuzz_stream fuzz_udp fuzz_room_config fuzz_bvh fuzz_map_decoder fuzz_map_payload fuzz_admin fuzz_obj fuzz_vmc)
fi
command -v clang++-14 >/dev/null || { echo "fuzz.sh: clang++-14 missing (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 1; }
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -O1 -g"
cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DHOI_FUZZ=ON \
  -DHOI_BUILD_TESTS=ON -DHOI_BUILD_BENCH=OFF -DHOI_WERROR=OFF >/dev/null
cmake --build build/fuzz -j2 --target "${targets[@]}"
status=0
for t in "${targets[@]}"; do
  corpus="tests/fuzz/corpus/$t"
  work="build/fuzz/corpus/$t"
  findings="build/fuzz/findings/$t"
  mkdir -p "$work" "$findings"
  [ -d "$corpus" ] && cp -n "$corpus"/* "$work"/ 2>/dev/null || true
  echo "== $t: ${seconds} s"
  if ! ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      "build/fuzz/tests/fuzz/$t" -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=4096 \
      -artifact_prefix="$findings/" -print_final_stats=1 "$work" 2>"build/fuzz/$t.log"; then
    echo "fuzz.sh: $t FOUND A CRASH (build/fuzz/$t.log, inputs in $findings)" >&2
    tail -n 40 "build/fuzz/$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "build/fuzz/$t.log" | tr '\n' ' '
    echo
  fi
done
exit "$status"
