#!/usr/bin/env bash
# Builds the console line-editor libFuzzer target (tests/fuzz/fuzz_console.cpp) with clang
# (-fsanitize=fuzzer,address,undefined) and runs it for a bounded time, seeded with typed sessions (terminal key
# sequences, editing, overlong lines). Usage: run_fuzz_console.sh SOURCE_DIR WORK_DIR [SECONDS]
# Exit: 0 clean run, 77 clang/libFuzzer not available (ctest SKIP), anything else a crash or build failure.
set -euo pipefail
src=${1:?source dir}
work=${2:?work dir}
secs=${3:-15}
cxx=${TETRANAV_FUZZ_CXX:-$(command -v clang++ || command -v clang++-14 || true)}
if [[ -z "$cxx" ]]; then
  echo "run_fuzz_console.sh: clang++ not found; skipping" >&2
  exit 77
fi
mkdir -p "$work/corpus" "$work/artifacts"
if ! "$cxx" -std=c++17 -O1 -g -fno-exceptions -fno-rtti -fsanitize=fuzzer,address,undefined \
     -fno-sanitize-recover=undefined -I"$src" "$src/tests/fuzz/fuzz_console.cpp" "$src/firmware/app/console.cpp" \
     "$src/firmware/app/format.cpp" "$src/firmware/app/status.cpp" -o "$work/fuzz_console" 2> "$work/build.log"; then
  if grep -qE "libclang_rt.fuzzer|unsupported option '-fsanitize=fuzzer" "$work/build.log"; then
    echo "run_fuzz_console.sh: libFuzzer runtime missing (libclang-rt-dev); skipping" >&2
    exit 77
  fi
  cat "$work/build.log" >&2
  exit 1
fi
printf 'A b c\r' > "$work/corpus/plain"
printf 'AB\033[D\033[DX\bY\r\n' > "$work/corpus/arrows"
printf 'Q\033OH\033[F\033[3~\033[1;5C R\r' > "$work/corpus/home_end"
printf 'Z\tq\x7F\x7Fw\x03B 1 2 3 4 5 6 7 8\r' > "$work/corpus/edit"
head -c 200 /dev/zero | tr '\0' 'K' > "$work/corpus/long"
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$work/fuzz_console" -max_total_time="$secs" -max_len=512 -timeout=10 -rss_limit_mb=1024 -error_exitcode=1 \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus" 2>&1 | tail -n 25
exit "${PIPESTATUS[0]}"
