#!/usr/bin/env bash
# spurdyn run / sweep / table / tolerance as point studies: outputs, bad
# input, the journal (SIGKILL and SIGINT, then resume: byte-identical
# outputs, no point computed twice) and thread independence. TAP output.
set -u
SPURDYN=${1:?usage: test_run.sh path/to/spurdyn}
SPURDYN=$(cd "$(dirname "$SPURDYN")" && pwd)/$(basename "$SPURDYN")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/lib.sh"

# ---- a sweep: outputs ------------------------------------------------------
cat >"$work/sw.ini" <<'EOF'
[study]
name = sw
kind = sweep
[relief]
type = tip
gears = pinion
[sweep]
axis1 = operation.speed_rpm
values1 = 1000:500:2000
axis2 = relief.amount_um
values2 = 0, 10
plot_metrics = rms_bearing_accel, mesh_harmonic_1
EOF
check "run of a sweep study into results/<name> (in the working folder)" bash -c "cd '$work' && '$SPURDYN' run sw.ini --quiet"
check "  sweep.csv: a header with units and 3 x 2 points" bash -c "head -1 '$work/results/sw/sweep.csv' | grep -q '^point,operation_speed_rpm,relief_amount_um,converged,steady_periods,rms_bearing_accel' && test \$(wc -l < '$work/results/sw/sweep.csv') -eq 7"
check "  curves and heat maps of the plotted metrics" bash -c "cd '$work/results/sw' && test -s sweep_rms_bearing_accel.svg && test -s sweep_mesh_harmonic_1.png && test -s heatmap_rms_bearing_accel.svg && test -s heatmap_mesh_harmonic_1.png"
check "  sweep.md, sweep.json and the manifest" bash -c "cd '$work/results/sw' && grep -q '| operation.speed_rpm | relief.amount_um |' sweep.md && python3 -c \"import json; j = json.load(open('sweep.json')); assert j['points_total'] == 6 and j['axes'] == ['operation.speed_rpm', 'relief.amount_um']\" && grep -q 'sweep.csv' manifest.json && grep -q 'spurdyn run sw.ini' manifest.json"
# a point equals the simulate command at its values
check "  a point equals spurdyn simulate at its values, every quantity under the same name" bash -c "
'$SPURDYN' simulate --set relief.type=tip --set relief.gears=pinion --set operation.speed_rpm=1500 --set relief.amount_um=10 --json --quiet > '$work/one.json' &&
python3 -c \"
import csv, json
rows = list(csv.DictReader(open('$work/results/sw/sweep.csv')))
r = [x for x in rows if x['operation_speed_rpm'] == '1500' and x['relief_amount_um'] == '10'][0]
s = json.load(open('$work/one.json'))
names = ['rms_bearing_accel', 'rms_gear_bearing_accel', 'ppdte_um', 'mean_dte_um', 'pp_bearing_accel',
         'max_mesh_force_N', 'dynamic_factor', 'contact_loss_fraction', 'mesh_frequency_hz']
# the point keeps a record (its kurtosis), so it measures over a revolution
# of the orbit the shooting found and simulate over one period of it: the
# same to rounding
same = lambda a, b: abs(a - b) <= 1e-12 * max(abs(b), 1e-300)
for k in names:
    assert same(float(r[k]), s[k]), (k, r[k], s[k])
for k in range(5):
    assert same(float(r['mesh_harmonic_%d' % (k + 1)]), s['mesh_harmonics'][k]), k
\""
check "  each point says whether the shooting's orbit gave it, as simulate's outcome does" /usr/bin/python3 -c "
import csv, json
rows = list(csv.DictReader(open('$work/results/sw/sweep.csv')))
r = [x for x in rows if x['operation_speed_rpm'] == '1500' and x['relief_amount_um'] == '10'][0]
s = json.load(open('$work/one.json'))
assert r['shooting_accepted'] == ('1' if s['steady_state']['shooting']['outcome'] == 'accepted' else '0'), r
assert {x['shooting_accepted'] for x in rows} <= {'0', '1'}
"
check "the sweep command is the same as run with kind = sweep" bash -c "'$SPURDYN' sweep '$work/sw.ini' --out '$work/sw2' --quiet && cmp '$work/results/sw/sweep.csv' '$work/sw2/sweep.csv'"
check "sweep --json has one entry per point" bash -c "'$SPURDYN' sweep '$work/sw.ini' --json --quiet | python3 -c 'import json, sys; j = json.load(sys.stdin); assert len(j[\"points\"]) == 6'"

# a property: on both gears a tip and a root relief of one length act on the
# same stretches of the line of action, so every metric must agree
check "tip and root relief on both gears: the same response" bash -c "'$SPURDYN' sweep --quiet --set sweep.axis1=relief.type --set sweep.values1=tip,root --set relief.amount_um=10 --set relief.gears=both --json | python3 -c \"
import json, sys; a, b = json.load(sys.stdin)['points']
assert all(a[k] == b[k] for k in a if k != 'values') and a['rms_bearing_accel'] < 200
\""

# ---- bad input ---------------------------------------------------------------
printf '[study]\nkind = sweep\n[sweep]\naxis1 = gear.z1\nvalues1 = 20, 4\n' >"$work/bad1.ini"
check "a sweep value out of the key's range: exit 2" run 2 run "$work/bad1.ini" --out "$work/bad1"
check "  names file:line, the key and the range" bash -c "grep -qF 'bad1.ini:5' '$work/err' && grep -qF 'sweep.values1' '$work/err' && grep -qF 'gear.z1 = 4' '$work/err'"
check "  and writes nothing" test ! -e "$work/bad1"
printf '[study]\nkind = sweep\n[sweep]\naxis1 = gear.zz\nvalues1 = 1\n' >"$work/bad2.ini"
check "an unknown axis key: exit 2 naming sweep.axis1" bash -c "'$SPURDYN' run '$work/bad2.ini' --out '$work/bad2' 2>&1 | grep -q 'sweep.axis1'; test \${PIPESTATUS[0]} -eq 2"
check "a metric that does not exist: exit 2" run 2 sweep "$work/sw.ini" --set sweep.plot_metrics=loudness
check "  names sweep.plot_metrics" err_has "sweep.plot_metrics"
check "an earlier release's metric name: exit 2, naming the one name now" run 2 sweep "$work/sw.ini" --set sweep.plot_metrics=rms_accel
check "  the new name" err_has "'rms_accel' is now named rms_bearing_accel"
check "more than 8 plotted metrics: exit 2" run 2 sweep "$work/sw.ini" --set sweep.plot_metrics=mesh_harmonic_1,mesh_harmonic_2,mesh_harmonic_3,mesh_harmonic_4,mesh_harmonic_5,ppdte_um,rms_bearing_accel,kurtosis_bearing_accel,pp_bearing_accel
check "a study kind that does not exist: exit 2" run 2 run --set study.kind=dance

# ---- the journal: SIGKILL, then resume ----------------------------------------
# the shared 82-point sweep, on 2 threads
{ cat "$(dirname "$0")/data/sweep-82.ini"; echo "threads = 2"; } >"$work/long.ini"
check "an uninterrupted sweep of 82 points" run 0 run "$work/long.ini" --out "$work/full" --quiet
"$SPURDYN" run "$work/long.ini" --out "$work/part" --quiet >/dev/null 2>&1 &
pid=$!
wait_lines "$work/part/run.journal" 11
kill -KILL "$pid"
wait "$pid" 2>/dev/null
killed=$?
journaled=$(($(wc -l <"$work/part/run.journal") - 1))
# a copy whose last whole line is cut short, as by a kill while writing it
# (the kill may itself have cut the last line: points finish in groups, and
# a group's lines are written one after another)
cp -r "$work/part" "$work/cut"
head -n "$((journaled + 1))" "$work/part/run.journal" | head -c -40 >"$work/cut/run.journal"
check "SIGKILL mid-way (exit 137) with $journaled points in the journal" test "$killed" -eq 137 -a "$journaled" -ge 10 -a "$journaled" -lt 82
check "  no outputs yet" test ! -e "$work/part/sweep.csv"
check "the same command resumes" run 0 run "$work/long.ini" --out "$work/part"
check "  and computes only the points not in the journal" bash -c "grep -q 'resuming: $journaled of 82 points are in the journal' '$work/err' && grep -q '82 points, $journaled from the journal, $((82 - journaled)) computed' '$work/err'"
check "  sweep.csv is byte-identical to the uninterrupted run's" cmp "$work/full/sweep.csv" "$work/part/sweep.csv"
check "  so are psd.csv and sweep.json" bash -c "cmp '$work/full/psd.csv' '$work/part/psd.csv' && cmp '$work/full/sweep.json' '$work/part/sweep.json'"
check "  and the journal is gone" test ! -e "$work/part/run.journal"
check "a journal whose last line was cut: that point is recomputed, the rest kept" run 0 run "$work/long.ini" --out "$work/cut"
check "  resumed from $((journaled - 1)) points, byte-identical" bash -c "grep -q 'resuming: $((journaled - 1)) of 82' '$work/err' && cmp '$work/full/sweep.csv' '$work/cut/sweep.csv'"

# SIGINT: stops cleanly, says so, the journal keeps the finished points
"$SPURDYN" run "$work/long.ini" --out "$work/int" --quiet >/dev/null 2>"$work/interr" &
pid=$!
wait_lines "$work/int/run.journal" 6
kill -INT "$pid"
wait "$pid"
check "SIGINT during a sweep: exit 130 and a message saying how to resume" bash -c "test $? -eq 130 && grep -q 'interrupted by SIGINT' '$work/interr' && grep -q 'resumes from there' '$work/interr'"
check "  the finished points are written, the rest marked not_run, the journal kept" bash -c "grep -q ',ok\$' '$work/int/sweep.csv' && grep -q ',not_run\$' '$work/int/sweep.csv' && python3 -c \"import json; assert json.load(open('$work/int/sweep.json'))['interrupted'] is True\" && test -f '$work/int/run.journal'"
check "  resumed: byte-identical" bash -c "'$SPURDYN' run '$work/long.ini' --out '$work/int' --quiet && cmp '$work/full/sweep.csv' '$work/int/sweep.csv'"

# a journal of another study is refused
mkdir -p "$work/other"
printf 'spurdyn-journal 2 sweep points=82 record=1 study=0000000000000000\n' >"$work/other/run.journal"
check "a journal of another study: exit 2" run 2 run "$work/long.ini" --out "$work/other"
check "  says so" err_has "journal of another study"

# damaged records (a value edited to nan, a digit changed) fail their
# checksum: their points are computed again, and the run says so
interrupted() { # interrupted DIR: a SIGINT-ed run of long.ini with >= 6 journal lines in DIR
    "$SPURDYN" run "$work/long.ini" --out "$1" --quiet >/dev/null 2>&1 &
    local pid=$!
    wait_lines "$1/run.journal" 6
    kill -INT "$pid"
    wait "$pid" 2>/dev/null
}
interrupted "$work/dmg"
n_dmg=$(($(wc -l <"$work/dmg/run.journal") - 1))
sed -i '2s/ [^ ]* #/ nan #/; 3s/0x1\./0x2./' "$work/dmg/run.journal"
check "damaged journal records: the run completes" run 0 run "$work/long.ini" --out "$work/dmg"
check "  2 records computed again, the rest resumed, byte-identical" bash -c "grep -q '2 journal records were damaged' '$work/err' && grep -q 'resuming: $((n_dmg - 2)) of 82' '$work/err' && cmp '$work/full/sweep.csv' '$work/dmg/sweep.csv'"

# the output folder's name is a name, not a pattern: 'r?n' never reads
# run/'s journal, 'res[1]' resumes its own
interrupted "$work/g/run"
check "a folder named r?n beside run/: starts afresh" run 0 run "$work/long.ini" --out "$work/g/r?n"
check "  and leaves run/'s journal alone" bash -c "! grep -q resuming '$work/err' && test -s '$work/g/run/run.journal'"
interrupted "$work/g/res[1]"
check "a folder named res[1] resumes its own journal" run 0 run "$work/long.ini" --out "$work/g/res[1]"
check "  (resuming, byte-identical)" bash -c "grep -q 'resuming:' '$work/err' && cmp '$work/full/sweep.csv' '$work/g/res[1]/sweep.csv'"

# the journal touches only its own files
mkdir -p "$work/usr"
echo mine >"$work/usr/run.journal.bak"
echo also mine >"$work/usr/run.journal.tmp"
check "a run beside a user's run.journal.bak and run.journal.tmp" run 0 run "$work/long.ini" --out "$work/usr" --quiet
check "  leaves both as they were" bash -c "test \"\$(cat '$work/usr/run.journal.bak')\" = mine && test \"\$(cat '$work/usr/run.journal.tmp')\" = 'also mine' && test ! -e '$work/usr/run.journal'"

# ---- thread independence -------------------------------------------------------
check "tolerance on 1 thread" run 0 tolerance --quiet --tolerances 5,20 --draws 6 --set errors.variation=0.5 --set tolerance.threads=1 --out "$work/t1"
check "tolerance on 2 threads: identical tolerance.csv and tolerance.json" bash -c "'$SPURDYN' tolerance --quiet --tolerances 5,20 --draws 6 --set errors.variation=0.5 --set tolerance.threads=2 --out '$work/t2' && cmp '$work/t1/tolerance.csv' '$work/t2/tolerance.csv' && cmp '$work/t1/tolerance.json' '$work/t2/tolerance.json'"
check "a sweep on 1 and 2 threads: identical" bash -c "'$SPURDYN' sweep '$work/sw.ini' --set sweep.threads=1 --out '$work/th1' --quiet && '$SPURDYN' sweep '$work/sw.ini' --set sweep.threads=2 --out '$work/th2' --quiet && cmp '$work/th1/sweep.csv' '$work/th2/sweep.csv'"

# ---- a Latin hypercube, spectra and traces ----------------------------------------
check "a Latin hypercube of 5 points with traces" run 0 sweep --quiet --set sweep.design=lhs --set sweep.samples=5 --set sweep.axis1=relief.amount_um --set sweep.values1=0:20 --set relief.type=tip --set sweep.traces=true --out "$work/lhs"
check "  5 rows, traces.csv of 5 x 513 samples, a scatter" bash -c "test \$(wc -l < '$work/lhs/sweep.csv') -eq 6 && test \$(wc -l < '$work/lhs/traces.csv') -eq \$((5 * 513 + 1)) && test -s '$work/lhs/sweep_rms_bearing_accel.png' && test -s '$work/lhs/traces.png'"

# ---- a design table ---------------------------------------------------------------
check "a design table of 2 torques" run 0 table --quiet --set sweep.axis1=operation.torque_Nm --set sweep.values1=60,120 --set optimise.global_evaluations=8 --set optimise.local_evaluations=6 --set optimise.pitted=false --out "$work/tab"
check "  table.md with the optimum (linear, as optimise.relief_shapes says) beside the baseline and the classic rule" bash -c "grep -q '| tip linear |' '$work/tab/table.md' && grep -q '| operation.torque_Nm | best relief | x1 | amount \[um\] | length \[mm\] | objective | baseline | classic |' '$work/tab/table.md' && test \$(grep -c '^| 60 \|^| 120 ' '$work/tab/table.md') -eq 2"
check "  table.csv names each design's relief type and shape in words" /usr/bin/python3 -c "
import csv
rows = list(csv.DictReader(open('$work/tab/table.csv')))
types = [r[k] for r in rows for k in r if k.endswith('_relief_type')]
shapes = [r[k] for r in rows for k in r if k.endswith('_relief_shape')]
assert types and set(types) <= {'none', 'tip', 'root', 'tip+root', ''}, set(types)
assert 'tip' in types and set(shapes) <= {'linear', 'parabolic', ''}, set(shapes)
"
check "  the optimum is no worse than the classic rule it starts from" python3 -c "
import json; j = json.load(open('$work/tab/table.json'))
for p in j['points']:
    assert p['healthy']['objective'] <= p['classic']['objective'] + 1e-9, p
    assert p['baseline']['design']['relief.amount_um'] == 0"

echo "1..$n"
[ "$failed" -eq 0 ]
