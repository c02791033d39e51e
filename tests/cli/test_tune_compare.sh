#!/usr/bin/env bash
# `ptsurg tune` and the fair `ptsurg compare` (issue 9):
#  - tune: bad arguments exit 2 with one "ptsurg: error:" line naming the argument;
#    a small budget from a deliberately bad start writes a YAML fragment whose gains
#    load back into the scenario and lower the objective it reports;
#  - compare: prints fault-free and faulted settling, the effort ratio and the
#    ptftc-nolearn ablation; a run that leaves the physical range is DIVERGED in the
#    table and in comparison.json, with null figures (not averaged).
#
# Usage: bash test_tune_compare.sh <path-to-ptsurg> <repo-root>
set -u

PTSURG=${1:?usage: test_tune_compare.sh <path-to-ptsurg> <repo-root>}
ROOT=${2:?usage: test_tune_compare.sh <path-to-ptsurg> <repo-root>}
SCENARIO="$ROOT/deploy/scenarios/step.yaml"

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
failures=0
fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}

expect_bad() {  # NAME EXPECTED -- args...
  local name=$1 expected=$2
  shift 3
  "$PTSURG" "$@" >"$TMP/stdout" 2>"$TMP/stderr"
  local rc=$?
  [ "$rc" -eq 2 ] || fail "$name" "exit code $rc, expected 2 (stderr: $(cat "$TMP/stderr"))"
  [ "$(wc -l <"$TMP/stderr")" -eq 1 ] || fail "$name" "stderr is not one line: $(cat "$TMP/stderr")"
  grep -q '^ptsurg: error: ' "$TMP/stderr" || fail "$name" "no 'ptsurg: error: ': $(cat "$TMP/stderr")"
  grep -qF -- "$expected" "$TMP/stderr" || fail "$name" "stderr does not name '$expected': $(cat "$TMP/stderr")"
}

# Short version of the step scenario: steps at 0, 1 s and 2 s, 3 s long, no faults.
SHORT=(--set sim.duration_s=3 --set reference.steps.1.t_s=1 --set reference.steps.2.t_s=2)

# --- tune: bad arguments ----------------------------------------------------
expect_bad "tune ptftc" "--controller" -- tune "$SCENARIO" --controller ptftc
expect_bad "tune unknown controller" "--controller" -- tune "$SCENARIO" --controller lqr
expect_bad "tune no controller" "--controller" -- tune "$SCENARIO"
expect_bad "tune budget 1" "--budget" -- tune "$SCENARIO" --controller pid --budget 1
expect_bad "tune budget not a number" "--budget" -- tune "$SCENARIO" --controller pid --budget many
expect_bad "tune negative effort weight" "--effort-weight" -- tune "$SCENARIO" --controller pid --effort-weight -1
expect_bad "tune missing scenario" "$TMP/none.yaml" -- tune "$TMP/none.yaml" --controller pid
expect_bad "tune bad --set" "controller.pid.kq" -- tune "$SCENARIO" --controller pid --set controller.pid.kq=1
expect_bad "tune --out parent missing" "$TMP/no/such" -- tune "$SCENARIO" --controller pid --out "$TMP/no/such/gains.yaml"
touch "$TMP/exists.yaml"
expect_bad "tune --out exists" "--force" -- tune "$SCENARIO" --controller pid --out "$TMP/exists.yaml"

# --- tune: a small budget beats a deliberately bad start ---------------------
BAD=(--set controller.pid.kp=4 --set controller.pid.ki=0.5 --set controller.pid.kd=1)
"$PTSURG" tune "$SCENARIO" --controller pid --budget 12 "${SHORT[@]}" "${BAD[@]}" --out "$TMP/pid.yaml" \
  >"$TMP/tune.out" 2>"$TMP/tune.err"
rc=$?
[ "$rc" -eq 0 ] || fail "tune pid" "exit $rc: $(cat "$TMP/tune.err")"
[ -s "$TMP/pid.yaml" ] || fail "tune pid" "no --out file"
grep -q '^# start: kp 4, ki 0.5, kd 1: J = ' "$TMP/pid.yaml" || fail "tune pid" "start line missing: $(cat "$TMP/pid.yaml")"
j_start=$(sed -n 's/^# start: .*: J = \([0-9.e+-]*\).*/\1/p' "$TMP/pid.yaml")
j_found=$(sed -n 's/^# found: .*: J = \([0-9.e+-]*\).*/\1/p' "$TMP/pid.yaml")
awk -v a="$j_found" -v b="$j_start" 'BEGIN { exit !(a + 0 < 0.9 * b) }' ||
  fail "tune pid" "found J $j_found not below 0.9 x the start J $j_start"
kp=$(sed -n 's/^    kp: //p' "$TMP/pid.yaml")
ki=$(sed -n 's/^    ki: //p' "$TMP/pid.yaml")
kd=$(sed -n 's/^    kd: //p' "$TMP/pid.yaml")
[ -n "$kp" ] && [ -n "$ki" ] && [ -n "$kd" ] || fail "tune pid" "gains missing: $(cat "$TMP/pid.yaml")"
# The fragment is the scenario's own keys: applied with --set, the scenario loads and runs.
"$PTSURG" sim "$SCENARIO" --controller pid "${SHORT[@]}" --set "controller.pid={kp: $kp, ki: $ki, kd: $kd}" \
  --out "$TMP/tuned_sim" --no-plots >/dev/null 2>"$TMP/sim.err" || fail "tuned sim" "$(cat "$TMP/sim.err")"

# --- compare: fault-free and faulted settling, effort ratio, the ablation ----
"$PTSURG" compare "$SCENARIO" "${SHORT[@]}" --set channels.sensor_fault_rad.0.onset_s=1.5 \
  --out "$TMP/cmp" --no-plots >"$TMP/cmp.out" 2>"$TMP/cmp.err"
rc=$?
[ "$rc" -eq 0 ] || fail "compare" "exit $rc: $(cat "$TMP/cmp.err")"
for row in "settling max, faults on (s)" "settling max, fault-free (s)" "effort ratio int u^2 (x/ptftc)" \
  "settling max ratio, no fault (x/ptftc)" "ptftc-nolearn" "diverged, faults on"; do
  grep -qF "$row" "$TMP/cmp.out" || fail "compare" "row '$row' missing: $(cat "$TMP/cmp.out")"
done
for f in ptftc/metrics.json ptftc-nolearn/metrics.json smc/fault_free_metrics.json pid/fault_free_metrics.json; do
  [ -s "$TMP/cmp/$f" ] || fail "compare" "$f missing"
done
grep -q '"controller.ptftc.dnn.gamma=0"' "$TMP/cmp/ptftc-nolearn/metrics.json" ||
  fail "compare" "the ablation's metrics.json does not record dnn.gamma=0"

# --- compare: a run out of the physical range is flagged, not averaged -------
"$PTSURG" compare "$SCENARIO" "${SHORT[@]}" --set metrics.physical_theta_max_rad=0.2 \
  --out "$TMP/div" --no-plots >"$TMP/div.out" 2>"$TMP/div.err"
rc=$?
[ "$rc" -eq 0 ] || fail "diverged compare" "exit $rc: $(cat "$TMP/div.err")"
grep -q '^diverged, faults on .*DIVERGED' "$TMP/div.out" || fail "diverged compare" "no DIVERGED row: $(cat "$TMP/div.out")"
grep -q 'pid diverged (faults on): theta_[12] = ' "$TMP/div.out" || fail "diverged compare" "no reason line"
python3 - "$TMP/div/comparison.json" "$TMP/div/pid/metrics.json" <<'PY' || fail "diverged compare" "JSON check failed"
import json, sys
c = json.load(open(sys.argv[1]))
m = json.load(open(sys.argv[2]))
assert c["summary"]["pid"]["diverged"] is True, c["summary"]["pid"]
assert c["summary"]["pid"]["tracking_rms_rad"] == [None, None]
assert m["divergence"]["diverged"] is True and m["divergence"]["t_s"] is not None
assert m["tracking"]["rms_rad"] == [None, None] and m["effort"]["integral_u2"] is None
PY

# `sim` of an out-of-range run says so and writes the flag.
"$PTSURG" sim "$SCENARIO" "${SHORT[@]}" --controller pid --set metrics.physical_theta_max_rad=0.2 \
  --out "$TMP/div_sim" --no-plots >"$TMP/dsim.out" 2>&1 || fail "diverged sim" "$(cat "$TMP/dsim.out")"
grep -q 'DIVERGED' "$TMP/dsim.out" || fail "diverged sim" "summary does not say DIVERGED: $(cat "$TMP/dsim.out")"

if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "tune/compare: all checks passed"
