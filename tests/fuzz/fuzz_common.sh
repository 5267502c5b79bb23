# Sourced by the run_fuzz_*.sh scripts (bash): the parts every bounded libFuzzer run shares.
#   fuzz_build NAME FLAG... -- SOURCE...   builds $work/NAME with clang (-fsanitize=fuzzer,address,undefined
#                                          plus FLAGs); exits 77 (ctest SKIP) when clang++ or its libFuzzer
#                                          runtime is missing, 1 on a build error
#   fuzz_run NAME MAX_LEN                  runs $work/NAME on $work/corpus for $secs seconds; its exit status
#                                          is the script's (0 clean, anything else a crash)
# The caller sets src, work and secs; $work/corpus and $work/artifacts are made here.
fuzz_build() {
  local name=$1
  shift
  local flags=() sources=()
  while [[ $# -gt 0 && "$1" != "--" ]]; do flags+=("$1"); shift; done
  shift
  sources=("$@")
  local cxx=${TETRANAV_FUZZ_CXX:-$(command -v clang++ || command -v clang++-14 || true)}
  if [[ -z "$cxx" ]]; then
    echo "$name: clang++ not found; skipping" >&2
    exit 77
  fi
  mkdir -p "$work/corpus" "$work/artifacts"
  if ! "$cxx" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
       -I"$src" "${flags[@]}" "${sources[@]}" -o "$work/$name" 2> "$work/build.log"; then
    if grep -qE "libclang_rt.fuzzer|unsupported option '-fsanitize=fuzzer" "$work/build.log"; then
      echo "$name: libFuzzer runtime missing (libclang-rt-dev); skipping" >&2
      exit 77
    fi
    cat "$work/build.log" >&2
    exit 1
  fi
}

fuzz_run() {
  local name=$1 max_len=$2
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$work/$name" -max_total_time="$secs" -max_len="$max_len" -timeout=10 -rss_limit_mb=1024 -error_exitcode=1 \
    -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus" 2>&1 | tail -n 25
  return "${PIPESTATUS[0]}"
}
