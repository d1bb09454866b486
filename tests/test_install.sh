#!/usr/bin/env bash
# TAP: `meson install` into a staging root: the command, libspurdyn.so (the
# public API its only exports), the headers and spurdyn.pc are there; a
# program built with pkg-config's flags against them compiles, links and
# gives the command's numbers; the installed command runs on the library.
# usage: test_install.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
n=0
fail=0
check() { # check DESCRIPTION COMMAND...
    local what=$1
    shift
    n=$((n + 1))
    if "$@" >/dev/null 2>"$root/err"; then
        echo "ok $n - $what"
    else
        echo "not ok $n - $what"
        sed 's/^/#   /' "$root/err" | head -5
        fail=1
    fi
}
check "meson install into a staging root" meson install -C "$build" --destdir "$root/stage" \
    --no-rebuild --quiet
lib=$(find "$root/stage" -name 'libspurdyn.so' | head -1)
pc=$(find "$root/stage" -name 'spurdyn.pc' | head -1)
exe=$(find "$root/stage" -path '*/bin/spurdyn' | head -1)
hdr=$(find "$root/stage" -path '*/include/spurdyn/study.h' | head -1)
check "installed: bin/spurdyn, libspurdyn.so, spurdyn.pc, include/spurdyn/" \
    test -x "$exe" -a -f "$lib" -a -f "$pc" -a -f "$hdr" -a -f "$(dirname "$hdr")/version.h"
exports() { nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBRV]$/ {print $3}'; }
check "the library exports spurdyn_* names only ($(exports | wc -l) of them)" \
    test -z "$(exports | grep -v '^spurdyn_')" -a -n "$(exports)"
export PKG_CONFIG_PATH="$(dirname "$pc")" PKG_CONFIG_SYSROOT_DIR="$root/stage"
flags=$(pkg-config --cflags --libs spurdyn 2>"$root/pcerr")
check "pkg-config knows spurdyn ($(pkg-config --modversion spurdyn 2>/dev/null))" test -n "$flags"
# a sanitized build's library needs its runtime in the program too
san=$(meson introspect "$build" --buildoptions |
    python3 -c 'import json, sys; print(next(o["value"] for o in json.load(sys.stdin) if o["name"] == "b_sanitize"))')
[ "$san" = none ] && san_flags="" || san_flags="-fsanitize=$san"
# shellcheck disable=SC2086
check "a user's program builds against the installed headers and library" \
    cc -std=c17 -Wall -Werror $san_flags -o "$root/consumer" "$src/tests/install/consumer.c" $flags
libdir=$(dirname "$lib")
got=$(LD_LIBRARY_PATH="$libdir" "$root/consumer" 2>/dev/null)
want=$(LD_LIBRARY_PATH="$libdir" "$exe" simulate --json --quiet 2>/dev/null |
    python3 -c 'import json, sys; print(repr(json.load(sys.stdin)["rms_bearing_accel"]))')
same() { python3 -c "import sys; sys.exit(0 if float('$1') == float('$2') else 1)"; }
check "it gives the installed command's case A RMS to the last digit ($got = $want)" \
    same "${got:-nan}" "${want:-nan}"
tool=$(find "$root/stage" -path '*/share/spurdyn/tools/fe_reference.py' | head -1)
check "the finite-element tool mesh.model = fe runs is installed, with its modules" \
    test -f "$tool" -a -f "$(dirname "$tool")/spurdyn_tool.py" -a -f "$(dirname "$tool")/fe/model.py"
check "the installed tool runs (its --help)" python3 "$tool" --help
check "the installed command runs on the installed library" \
    sh -c "LD_LIBRARY_PATH='$libdir' ldd '$exe' | grep -q '$libdir/libspurdyn.so'"
echo "1..$n"
exit $fail
