#!/bin/sh
# Fuzzes the study parser, validator and --set parser, the journal's
# record reader and the finite-element stiffness table's reader, with
# libFuzzer (clang, ASan + UBSan) for SECONDS in all (default 300; a half,
# a quarter and a quarter) and fails on any crash, leak or
# sanitizer report. New crash reproducers land in tests/fuzz/crashes/ and
# should be added to tests/fuzz/corpus/ once fixed (they are replayed by
# every build's test suite). usage: sh tools/fuzz.sh [SECONDS]
set -eu
seconds=${1:-300}
cd "$(dirname "$0")/.."
out=build-fuzz
mkdir -p "$out" tests/fuzz/crashes
[ -f build/build.ninja ] || meson setup build >/dev/null
# the library's sources but the CLI, the output module and the
# instruction-set lane kernels (the portable one stands in)
srcs=$(find src -name '*.c' ! -path 'src/cli/*' ! -path 'src/output/*' ! -name 'lanes_avx*' | sort)
clang -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -Wno-psabi \
    -D_XOPEN_SOURCE=700 -Iinclude -Ibuild/include -Isrc $(pkg-config --cflags ipopt) \
    tests/fuzz/fuzz_study.c $srcs -o "$out/fuzz_study" \
    $(pkg-config --libs gsl inih nlopt ipopt fftw3) -fopenmp -lm
clang -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -Wno-psabi \
    -D_XOPEN_SOURCE=700 -Iinclude -Ibuild/include -Isrc $(pkg-config --cflags ipopt) \
    tests/fuzz/fuzz_fe_table.c $srcs -o "$out/fuzz_fe_table" \
    $(pkg-config --libs gsl inih nlopt ipopt fftw3) -fopenmp -lm
fuzz() { # fuzz NAME SECONDS: runs build-fuzz/NAME on a copy of its corpus
    local name=$1 secs=$2 corpus="$out/corpus-$1" log="$out/$1.log"
    rm -rf "$corpus"
    cp -r "tests/fuzz/$3" "$corpus"
    if "$out/$name" -max_total_time="$secs" -max_len=4096 -print_final_stats=1 \
        -artifact_prefix=tests/fuzz/crashes/ "$corpus" >"$log" 2>&1; then
        runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
        cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
        echo "fuzz: $name, ${secs} s, ${runs} executions, ${cov}, no crash"
    else
        echo "fuzz: $name FAILED, see $log and tests/fuzz/crashes/"
        tail -30 "$log"
        return 1
    fi
}
# the journal's record reader: a third of the time
clang -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -D_XOPEN_SOURCE=700 -Isrc/cli tests/fuzz/fuzz_journal.c src/cli/journal_record.c \
    -o "$out/fuzz_journal"
fuzz fuzz_study "$((seconds - 2 * (seconds / 4)))" corpus
fuzz fuzz_journal "$((seconds / 4))" corpus-journal
fuzz fuzz_fe_table "$((seconds / 4))" corpus-fe-table
