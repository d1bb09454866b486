#!/bin/sh
# Fuzzes the study parser, validator and --set parser with libFuzzer (clang,
# ASan + UBSan) for SECONDS (default 300) and fails on any crash, leak or
# sanitizer report. New crash reproducers land in tests/fuzz/crashes/ and
# should be added to tests/fuzz/corpus/ once fixed (they are replayed by
# every build's test suite). usage: sh tools/fuzz.sh [SECONDS]
set -eu
seconds=${1:-300}
cd "$(dirname "$0")/.."
out=build-fuzz
mkdir -p "$out" tests/fuzz/crashes
[ -f build/build.ninja ] || meson setup build >/dev/null
srcs="src/core/status.c src/geometry/geometry.c src/mesh/stiffness.c src/mesh/table.c
src/contact/contact.c src/study/keys.c src/study/study.c src/model/params.c src/model/model.c
src/solver/integrator.c src/sim/simulate.c src/sim/batch.c src/sim/lanes_generic.c
src/optim/optim.c src/optim/schedule.c"
clang -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -Wno-psabi \
    -D_XOPEN_SOURCE=700 -Iinclude -Ibuild/include -Isrc $(pkg-config --cflags ipopt) \
    tests/fuzz/fuzz_study.c $srcs -o "$out/fuzz_study" \
    $(pkg-config --libs gsl inih nlopt ipopt) -fopenmp -lm
corpus="$out/corpus"
rm -rf "$corpus"
cp -r tests/fuzz/corpus "$corpus"
log="$out/fuzz.log"
if "$out/fuzz_study" -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 \
    -artifact_prefix=tests/fuzz/crashes/ "$corpus" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
    echo "fuzz: study parser, ${seconds} s, ${runs} executions, ${cov}, no crash"
else
    echo "fuzz: FAILED, see $log and tests/fuzz/crashes/"
    tail -30 "$log"
    exit 1
fi
