#!/usr/bin/env bash
# `ptsurg alarms` end to end, through the command line:
#   - bad input: no mode, a missing journal (exit 2), a file that is not a journal
#     (exit 1), a malformed alarm id (exit 2), no supervisor on the domain (exit 1);
#   - `ptsurg run` of the step scenario (f_a from 4 s, f_s from 6 s): a live console
#     started before it shows the sensor-fault alarms of both joints as they are
#     raised; the run leaves a journal in DIR/logs whose history (table and JSON)
#     holds both faults' alarms on both joints, the same ones metrics.json reports;
#   - against a live supervisor whose journal is corrupt: `--live --once` shows the
#     high-priority journal alarm, `ack ID` acknowledges it, `resume` is refused
#     (the plant is not held).
#
# Usage: bash test_alarms_cli.sh <path-to-ptsurg> <repo-root> <domain>
set -u

PTSURG=${1:?usage: test_alarms_cli.sh <ptsurg> <repo-root> <domain>}
ROOT=${2:?usage: test_alarms_cli.sh <ptsurg> <repo-root> <domain>}
DOMAIN=${3:?usage: test_alarms_cli.sh <ptsurg> <repo-root> <domain>}
SUPERVISOR="$(dirname "$PTSURG")/../services/bin/ptsurg-supervisor"
SCENARIO="$ROOT/deploy/scenarios/step.yaml"
DDS=(--domain "$DOMAIN" --profile ptsurg_test --qos-file "$ROOT/deploy/qos/ptsurg_qos.xml")

TMP=$(mktemp -d)
SUP_PID=""
cleanup() {
  if [ -n "$SUP_PID" ] && kill -0 "$SUP_PID" 2>/dev/null; then kill -TERM "$SUP_PID"; sleep 1; kill -KILL "$SUP_PID" 2>/dev/null; fi
  rm -rf "$TMP"
}
trap cleanup EXIT

failures=0
fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}
expect_exit() {  # name, code, command...
  local name=$1 code=$2
  shift 2
  "$@" >"$TMP/$name.out" 2>"$TMP/$name.err"
  local rc=$?
  [ "$rc" -eq "$code" ] || fail "$name" "exit $rc, expected $code: $(cat "$TMP/$name.err")"
}

# --- bad input ---------------------------------------------------------------
expect_exit no_mode 2 "$PTSURG" alarms
grep -q "give --journal FILE, --live" "$TMP/no_mode.err" || fail no_mode "message: $(cat "$TMP/no_mode.err")"
expect_exit missing 2 "$PTSURG" alarms --journal "$TMP/nope.sqlite"
grep -q "no such journal file" "$TMP/missing.err" || fail missing "message: $(cat "$TMP/missing.err")"
[ ! -e "$TMP/nope.sqlite" ] || fail missing "reading a missing journal created it"
printf 'not a database\n' >"$TMP/garbage.sqlite"
expect_exit garbage 1 "$PTSURG" alarms --journal "$TMP/garbage.sqlite"
grep -q "not an alarm journal" "$TMP/garbage.err" || fail garbage "message: $(cat "$TMP/garbage.err")"
expect_exit bad_id 2 "$PTSURG" alarms ack zz12 "${DDS[@]}"
grep -q "expected up to 8 hex digits" "$TMP/bad_id.err" || fail bad_id "message: $(cat "$TMP/bad_id.err")"
expect_exit nobody 1 "$PTSURG" alarms --live --once "${DDS[@]}" --timeout-s 1
grep -q "no supervisor on domain $DOMAIN" "$TMP/nobody.err" || fail nobody "message: $(cat "$TMP/nobody.err")"

# --- a run's journal, and a live console that was waiting for it ----------------
"$PTSURG" alarms --live "${DDS[@]}" --duration-s 120 >"$TMP/live_run.out" 2>"$TMP/live_run.err" &
LIVE_PID=$!
"$PTSURG" run "$SCENARIO" --set sim.duration_s=8 --clock lockstep "${DDS[@]}" --no-plots --out "$TMP/run" \
  >"$TMP/run.out" 2>&1 || fail run "ptsurg run failed: $(tail -3 "$TMP/run.out")"
sleep 1
kill -INT "$LIVE_PID" 2>/dev/null
wait "$LIVE_PID" || fail live_run "the live console exited $?: $(cat "$TMP/live_run.err")"
grep -q "supervisor connected on domain $DOMAIN" "$TMP/live_run.out" || fail live_run "never connected: $(head -5 "$TMP/live_run.out")"
for joint in theta_1 theta_2; do
  grep -E "^ALARM [0-9a-f]{8} high active sensor_fault $joint " "$TMP/live_run.out" >/dev/null \
    || fail live_run "no live sensor_fault on $joint: $(head -20 "$TMP/live_run.out")"
done
JOURNAL="$TMP/run/logs/alarms.sqlite"
if [ -s "$JOURNAL" ]; then
  expect_exit history 0 "$PTSURG" alarms --journal "$JOURNAL"
  for code in actuator_fault sensor_fault; do
    for joint in theta_1 theta_2; do
      grep -E "raised +[0-9a-f]{8} +$code +$joint " "$TMP/history.out" >/dev/null \
        || fail history "no raised $code on $joint in: $(head -20 "$TMP/history.out")"
    done
  done
  expect_exit history_json 0 "$PTSURG" alarms --journal "$JOURNAL" --json
  python3 - "$TMP/history_json.out" "$TMP/run/metrics.json" <<'PY' || fail history_json "JSON history does not match metrics.json"
import json, sys
h = json.load(open(sys.argv[1]))
m = json.load(open(sys.argv[2]))
raised = [(round(e["t_s"], 9), e["code"], e["channel"]) for e in h["entries"] if e["event"] == "raised"]
reported = [(round(a["t_s"], 9), a["code"], a["channel"]) for a in m["alarms"]]
assert raised and raised == reported, (raised, reported)
PY
else
  fail run "no journal at $JOURNAL"
fi

# --- a live supervisor with a corrupt journal -------------------------------------
printf 'torn write\n' >"$TMP/corrupt.sqlite"
"$SUPERVISOR" --config "$SCENARIO" "${DDS[@]}" --journal "$TMP/corrupt.sqlite" --startup-timeout-s 60 \
  >"$TMP/supervisor.log" 2>&1 &
SUP_PID=$!
expect_exit live 0 "$PTSURG" alarms --live --once "${DDS[@]}" --timeout-s 20
grep -E "HIGH +active.*journal" "$TMP/live.out" >/dev/null || fail live "no high journal alarm in: $(cat "$TMP/live.out")"
ID=$(grep -oE "HIGH +active +[^ ]* *[0-9a-f]{8}" "$TMP/live.out" | grep -oE "[0-9a-f]{8}$" | head -1)
if [ -n "$ID" ]; then
  expect_exit ack 0 "$PTSURG" alarms ack "$ID" "${DDS[@]}" --operator cli-test --timeout-s 20
  grep -q "acknowledged $ID" "$TMP/ack.out" || fail ack "output: $(cat "$TMP/ack.out")"
  expect_exit live_after 0 "$PTSURG" alarms --live --once "${DDS[@]}" --timeout-s 20
  grep -E "acknowledged +$ID" "$TMP/live_after.out" >/dev/null || fail live_after "not acknowledged: $(cat "$TMP/live_after.out")"
else
  fail live "no alarm id in: $(cat "$TMP/live.out")"
fi
expect_exit resume 1 "$PTSURG" alarms resume "${DDS[@]}" --operator cli-test --timeout-s 20
grep -q "RESUME refused: the plant is not held" "$TMP/resume.err" || fail resume "message: $(cat "$TMP/resume.err")"
kill -0 "$SUP_PID" 2>/dev/null || fail supervisor "the supervisor stopped: $(tail -3 "$TMP/supervisor.log")"

if [ "$failures" -ne 0 ]; then
  echo "$failures check(s) failed" >&2
  exit 1
fi
echo "ptsurg alarms: all checks passed"
