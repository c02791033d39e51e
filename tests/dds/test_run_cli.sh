#!/usr/bin/env bash
# `ptsurg run` end to end, through the command line: a lockstep run of the step
# scenario writes the same trace.csv as `ptsurg sim` (every value within 1e-9;
# the CSV holds %.17g, so equal doubles print equal), a metrics.json with the
# "dds" member, and the services' logs; a controller killed mid-run makes it exit
# non-zero naming the controller, within the test's time, leaving no process.
#
# Usage: bash test_run_cli.sh <path-to-ptsurg> <repo-root> <domain>
set -u

PTSURG=${1:?usage: test_run_cli.sh <ptsurg> <repo-root> <domain>}
ROOT=${2:?usage: test_run_cli.sh <ptsurg> <repo-root> <domain>}
DOMAIN=${3:?usage: test_run_cli.sh <ptsurg> <repo-root> <domain>}
SCENARIO="$ROOT/deploy/scenarios/step.yaml"
DDS=(--domain "$DOMAIN" --profile ptsurg_test --qos-file "$ROOT/deploy/qos/ptsurg_qos.xml")

TMP=$(mktemp -d)
RUN_PID=""
cleanup() {
  if [ -n "$RUN_PID" ] && kill -0 "$RUN_PID" 2>/dev/null; then kill -TERM "$RUN_PID"; sleep 1; kill -KILL "$RUN_PID" 2>/dev/null; fi
  rm -rf "$TMP"
}
trap cleanup EXIT

failures=0
fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}

# --- lockstep equals sim ------------------------------------------------------
"$PTSURG" sim "$SCENARIO" --set sim.duration_s=2 --no-plots --out "$TMP/sim" >"$TMP/sim.out" 2>&1 \
  || fail sim "ptsurg sim failed: $(tail -3 "$TMP/sim.out")"
"$PTSURG" run "$SCENARIO" --set sim.duration_s=2 --clock lockstep "${DDS[@]}" --no-plots --out "$TMP/run" \
  >"$TMP/run.out" 2>&1 || fail run "ptsurg run failed: $(tail -3 "$TMP/run.out")"

if [ -s "$TMP/sim/trace.csv" ] && [ -s "$TMP/run/trace.csv" ]; then
  head -1 "$TMP/sim/trace.csv" | cmp -s - <(head -1 "$TMP/run/trace.csv") || fail trace "headers differ"
  rows_sim=$(wc -l <"$TMP/sim/trace.csv")
  rows_run=$(wc -l <"$TMP/run/trace.csv")
  [ "$rows_sim" -eq "$rows_run" ] || fail trace "$rows_sim rows (sim) vs $rows_run rows (run)"
  worst=$(paste -d, "$TMP/sim/trace.csv" "$TMP/run/trace.csv" | awk -F, 'NR > 1 {
      n = NF / 2
      for (i = 1; i <= n; ++i) { d = $i - $(i + n); if (d < 0) d = -d; if (d > w) w = d }
    } END { printf "%.3g", w + 0 }')
  awk -v w="$worst" 'BEGIN { exit !(w <= 1e-9) }' || fail trace "largest difference $worst > 1e-9"
  echo "lockstep vs sim: largest difference $worst over $((rows_sim - 1)) rows"
else
  fail trace "trace.csv missing"
fi
grep -q '"dds": {' "$TMP/run/metrics.json" 2>/dev/null || fail metrics 'metrics.json has no "dds" member'
grep -q '"clock": "lockstep"' "$TMP/run/metrics.json" 2>/dev/null || fail metrics 'no "clock" in "dds"'
grep -q '"settling_time_s"' "$TMP/run/metrics.json" 2>/dev/null || fail metrics 'no settling_time_s (contract key)'
for s in plant estimator controller supervisor; do
  [ -s "$TMP/run/logs/$s.log" ] || fail logs "logs/$s.log missing"
done
[ -s "$TMP/run/scenario.yaml" ] || fail run "scenario.yaml missing"

# --- fault-resilience: every file equal to sim's -----------------------------
# The scenario's actuator fault and input delay (t = 20 s) and sensor fault
# (t = 35 s) moved into a 3 s run: trace.csv byte for byte, metrics.json up to
# its "runtime" member (alarms and detection latencies included).
FR="$ROOT/deploy/scenarios/fault-resilience.yaml"
FR_SET=(--set sim.duration_s=3
        --set "channels.actuator_fault_nm[0].onset_s=1" --set "channels.actuator_fault_nm[1].onset_s=1"
        --set "channels.input_delay_s[0].onset_s=1" --set "channels.input_delay_s[1].onset_s=1"
        --set "channels.sensor_fault_rad[0].onset_s=2" --set "channels.sensor_fault_rad[1].onset_s=2")
"$PTSURG" sim "$FR" "${FR_SET[@]}" --no-plots --out "$TMP/fr-sim" >"$TMP/fr-sim.out" 2>&1 \
  || fail fault-resilience "ptsurg sim failed: $(tail -3 "$TMP/fr-sim.out")"
"$PTSURG" run "$FR" "${FR_SET[@]}" --clock lockstep "${DDS[@]}" --no-plots --out "$TMP/fr-run" \
  >"$TMP/fr-run.out" 2>&1 || fail fault-resilience "ptsurg run failed: $(tail -3 "$TMP/fr-run.out")"
cmp -s "$TMP/fr-sim/trace.csv" "$TMP/fr-run/trace.csv" || fail fault-resilience "trace.csv differs from sim's"
contract() { sed '/^  "runtime": {/,$d' "$1"; }
diff <(contract "$TMP/fr-sim/metrics.json") <(contract "$TMP/fr-run/metrics.json") >"$TMP/fr.diff" \
  || fail fault-resilience "metrics.json differs from sim's: $(head -5 "$TMP/fr.diff")"
grep -q '"alarms": \[$' "$TMP/fr-run/metrics.json" || fail fault-resilience "no alarm raised (expected the faults' alarms)"

# --- a killed controller ------------------------------------------------------
"$PTSURG" run "$SCENARIO" --set sim.duration_s=300 --clock lockstep "${DDS[@]}" --no-plots --grace-s 1 \
  --out "$TMP/killed" >"$TMP/killed.out" 2>"$TMP/killed.err" &
RUN_PID=$!
controller=""
for _ in $(seq 1 300); do  # up to 30 s for start-up
  if grep -q "all services ready" "$TMP/killed.err"; then
    controller=$(sed -n 's/.*started controller (pid \([0-9]*\)).*/\1/p' "$TMP/killed.err" | head -1)
    break
  fi
  kill -0 "$RUN_PID" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$controller" ]; then
  fail killed "the run did not start: $(tail -3 "$TMP/killed.err")"
else
  sleep 0.5
  kill -KILL "$controller"
  for _ in $(seq 1 200); do kill -0 "$RUN_PID" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$RUN_PID" 2>/dev/null; then
    fail killed "ptsurg run still running 20 s after the controller was killed"
  else
    wait "$RUN_PID"
    rc=$?
    RUN_PID=""
    [ "$rc" -ne 0 ] || fail killed "exit code 0 after the controller was killed"
    grep -q "controller crashed (killed by signal 9" "$TMP/killed.err" \
      || fail killed "the error does not name the controller: $(tail -2 "$TMP/killed.err")"
    [ ! -e "$TMP/killed" ] || fail killed "--out was written although the run failed"
    for pid in $(sed -n 's/.*started [a-z]* (pid \([0-9]*\)).*/\1/p' "$TMP/killed.err"); do
      kill -0 "$pid" 2>/dev/null && fail killed "service pid $pid still running"
    done
    # no shared-memory port of this domain outlives the run (7400 + 250 d + [0, 250))
    first=$((7400 + 250 * DOMAIN))
    for f in /dev/shm/fastrtps_port*; do
      [ -e "$f" ] || continue
      n=${f##*fastrtps_port}
      n=${n%%_*}
      if [ "$n" -ge "$first" ] && [ "$n" -lt $((first + 250)) ]; then fail killed "$f left in /dev/shm"; fi
    done
  fi
fi
logdir=$(sed -n 's/.*service logs kept in \([^)]*\)).*/\1/p' "$TMP/killed.err" | head -1)
[ -n "$logdir" ] && rm -rf "$logdir"

if [ "$failures" -gt 0 ]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "ok"
