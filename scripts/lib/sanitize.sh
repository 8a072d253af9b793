# scripts/lib/sanitize.sh — sourced by scripts/test --sanitize and scripts/fuzz: the one
# sanitizer build tree both use, build-asan/ (clang-15, AddressSanitizer +
# UndefinedBehaviorSanitizer, libFuzzer coverage on every library, -O1 -g1).
#
# One tree, not two: the C++ tests run under the sanitizers from the same objects the
# fuzz targets link, so CI compiles the sources under ASan once (docs/fuzzing.md "In CI").
# The coverage instrumentation (-fsanitize=fuzzer-no-link) costs the tests little and
# only the fuzz_<name> executables link libFuzzer itself.
#
#   sanitize_build TARGET...   configure build-asan/ (first time, or when the build files
#                              changed) and build TARGET... (e.g. all, fuzz)
ATS_SANITIZE_BUILD_DIR="build-asan"

sanitize_build() {
  cmake -S . -B "$ATS_SANITIZE_BUILD_DIR" -DATS_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_C_COMPILER=clang-15 -DCMAKE_CXX_COMPILER=clang++-15 \
        "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1" \
        >"$ATS_SANITIZE_BUILD_DIR.configure.log" 2>&1 || { cat "$ATS_SANITIZE_BUILD_DIR.configure.log"; return 1; }
  local t
  for t in "$@"; do
    cmake --build "$ATS_SANITIZE_BUILD_DIR" -j "$(nproc)" --target "$t" || return 1
  done
}
