#!/usr/bin/env bash
# The MPI build (-Dmpi=enabled): points shared across ranks give the same
# numbers as one process, and journals of any number of ranks resume. TAP.
set -u
SPURDYN=${1:?usage: test_mpi.sh path/to/spurdyn mpirun}
MPIRUN=${2:?usage: test_mpi.sh path/to/spurdyn mpirun}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi=("$MPIRUN" --allow-run-as-root --oversubscribe -np 2)
. "$(dirname "$0")/lib.sh"
check() { # as lib.sh's, but shows the log of a failure
    local what=$1
    shift
    n=$((n + 1))
    if "$@" >"$work/log" 2>&1; then
        echo "ok $n - $what"
    else
        echo "not ok $n - $what"
        sed 's/^/#   /' "$work/log" | tail -20
        failed=$((failed + 1))
    fi
}
tol=(tolerance --quiet --tolerances 5,20 --draws 6 --pitted --set errors.variation=0.5)
check "tolerance in one process" "$SPURDYN" "${tol[@]}" --out "$work/t1"
check "tolerance on 2 ranks: identical tolerance.csv and tolerance.json" bash -c "$(printf '%q ' "${mpi[@]}" "$SPURDYN" "${tol[@]}") --out '$work/t2' && cmp '$work/t1/tolerance.csv' '$work/t2/tolerance.csv' && cmp '$work/t1/tolerance.json' '$work/t2/tolerance.json'"
# the shared 82-point sweep, one thread per rank
{ cat "$(dirname "$0")/data/sweep-82.ini"; echo "threads = 1"; } >"$work/sw.ini"
check "a sweep in one process" "$SPURDYN" run "$work/sw.ini" --out "$work/s1" --quiet
check "the sweep on 2 ranks: identical sweep.csv and psd.csv" bash -c "$(printf '%q ' "${mpi[@]}" "$SPURDYN") run '$work/sw.ini' --out '$work/s2' --quiet && cmp '$work/s1/sweep.csv' '$work/s2/sweep.csv' && cmp '$work/s1/psd.csv' '$work/s2/psd.csv'"
# stop a 2-rank run part-way (SIGTERM to both ranks, as scancel sends it;
# mpirun forwards its own SIGTERM only about 2 s later, by when a sweep in
# lanes can be finished), then resume it in one process: the journals of
# both ranks are read
"${mpi[@]}" "$SPURDYN" run "$work/sw.ini" --out "$work/s3" --quiet >/dev/null 2>&1 &
pid=$!
wait_lines "$work/s3/run.journal" 6
pkill -TERM -P "$pid"
wait "$pid" 2>/dev/null
check "a 2-rank run stopped part-way left journals of both ranks and a partial sweep.csv" bash -c "test -f '$work/s3/run.journal' && ls '$work/s3' | grep -q 'run.journal.rank1' && grep -q ',not_run\$' '$work/s3/sweep.csv'"
check "  resumed in one process: byte-identical" bash -c "'$SPURDYN' run '$work/sw.ini' --out '$work/s3' 2> '$work/err' >/dev/null && grep -q 'from the journal' '$work/err' && cmp '$work/s1/sweep.csv' '$work/s3/sweep.csv' && ! ls '$work/s3' | grep -q journal"
echo "1..$n"
[ "$failed" -eq 0 ]
