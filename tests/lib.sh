# Shared helpers of the shell tests (TAP). Needs $SPURDYN and $work.
n=0
failed=0
check() { # check "description" command...: passes when the command succeeds
    local what=$1
    shift
    n=$((n + 1))
    if "$@" >/dev/null 2>&1; then
        echo "ok $n - $what"
    else
        echo "not ok $n - $what"
        failed=$((failed + 1))
    fi
}
# run EXPECTED_STATUS args...: output in $work/out, $work/err
run() {
    local want=$1
    shift
    "$SPURDYN" "$@" >"$work/out" 2>"$work/err"
    local got=$?
    [ "$got" -eq "$want" ] || { echo "# exit $got, wanted $want: $*"; sed 's/^/#   /' "$work/err"; return 1; }
}
err_has() { grep -qF -- "$1" "$work/err" || { echo "# stderr lacks '$1':"; sed 's/^/#   /' "$work/err"; return 1; }; }
out_has() { grep -qF -- "$1" "$work/out"; }
# wait_lines FILE N: waits (up to 30 s) until FILE has at least N lines
wait_lines() {
    for _ in $(seq 1 3000); do
        [ -f "$1" ] && [ "$(wc -l <"$1")" -ge "$2" ] && return 0
        sleep 0.01
    done
    return 1
}
