#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for SECONDS (default 600).
# Crashers land in fuzz/crashers/<target>/; copy each into tests as a regression case.
#   tools/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang++ >/dev/null 2>&1; then
  echo "tools/fuzz.sh: clang++ not found; fuzzing needs clang with libFuzzer, which" \
       "tools/install-deps.sh does not install: apt-get install clang (Debian 12: clang 14)" >&2
  exit 1
fi
seconds=${1:-600}; shift || true
targets=("$@"); ((${#targets[@]})) || targets=(scene csv dump)
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DDRUMSIM_FUZZ=ON -DDRUMSIM_TESTS=OFF \
  -DDRUMSIM_BENCH=OFF -DDRUMSIM_BULLET=OFF -DDRUMSIM_RENDER=OFF >/dev/null
for t in "${targets[@]}"; do
  [ -f "fuzz/fuzz_$t.cpp" ] || continue
  cmake --build build-fuzz -j2 --target "fuzz_$t" >/dev/null
  work=build-fuzz/corpus-$t; mkdir -p "$work" "fuzz/crashers/$t"
  cp -n fuzz/corpus/$t/* "$work"/ 2>/dev/null || true
  dict=(); [ -f "fuzz/$t.dict" ] && dict=(-dict="fuzz/$t.dict")
  echo "== fuzz_$t for ${seconds}s"
  ./build-fuzz/fuzz/fuzz_$t "$work" "${dict[@]}" -max_total_time="$seconds" \
    -artifact_prefix="fuzz/crashers/$t/" -print_final_stats=1 2>&1 | grep -E "^(stat::|#[0-9]+ *DONE|==|SUMMARY)" || true
done
