#!/usr/bin/env bash
# DDS-Security through the command line (docs/security.md):
#   - `ptsurg security init DIR` makes a keystore (keys 0600) that `check` accepts;
#     init refuses to overwrite it; `check` of a tampered permissions file exits 2
#     naming it;
#   - `ptsurg run` and `ptsurg alarms` given that tampered keystore exit 2 naming the
#     file, with nothing written to --out and no service started;
#   - `ptsurg run` without --security or $PTSURG_SECURITY runs secured with a keystore
#     made for the run, says so, records "security": true, and removes the keystore;
#     `--security off` is a warning and records "security": false.
#
# Usage: bash test_security_cli.sh <path-to-ptsurg> <repo-root> <domain>
set -u

PTSURG=${1:?usage: test_security_cli.sh <ptsurg> <repo-root> <domain>}
ROOT=${2:?usage: test_security_cli.sh <ptsurg> <repo-root> <domain>}
DOMAIN=${3:?usage: test_security_cli.sh <ptsurg> <repo-root> <domain>}
SCENARIO="$ROOT/deploy/scenarios/step.yaml"
DDS=(--domain "$DOMAIN" --profile ptsurg_test --qos-file "$ROOT/deploy/qos/ptsurg_qos.xml")
unset PTSURG_SECURITY

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
failures=0
fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}

# --- init / check ---------------------------------------------------------------
KS="$TMP/ks"
"$PTSURG" security init "$KS" >"$TMP/init.out" 2>&1 || fail init "init failed: $(cat "$TMP/init.out")"
for id in plant estimator controller supervisor launcher console drill; do
  [ "$(stat -c %a "$KS/enclaves/$id/key.pem" 2>/dev/null)" = 600 ] || fail init "$id/key.pem is not mode 600"
done
"$PTSURG" security check "$KS" >"$TMP/check.out" 2>&1 || fail check "check of a fresh keystore failed: $(cat "$TMP/check.out")"
[ "$(grep -c ': ok' "$TMP/check.out")" -ge 7 ] || fail check "check did not list the 7 identities: $(cat "$TMP/check.out")"
"$PTSURG" security init "$KS" >"$TMP/init2.out" 2>&1
[ $? -eq 2 ] || fail init "a second init over the keystore did not exit 2"

PERM="$KS/enclaves/plant/permissions.p7s"
sed -i 's#<topic>ptsurg/heartbeat</topic>#<topic>ptsurg/actuator_command</topic>#' "$PERM"
"$PTSURG" security check "$KS" >"$TMP/check2.out" 2>&1
code=$?
[ $code -eq 2 ] || fail tampered "check of a tampered permissions file exited $code, not 2"
grep -q "$PERM" "$TMP/check2.out" || fail tampered "check did not name $PERM: $(cat "$TMP/check2.out")"

# --- run and alarms refuse it -----------------------------------------------------
"$PTSURG" run "$SCENARIO" --set sim.duration_s=0.5 "${DDS[@]}" --security "$KS" --no-plots --out "$TMP/bad" \
  >"$TMP/bad.out" 2>&1
code=$?
[ $code -eq 2 ] || fail run_tampered "ptsurg run with a tampered keystore exited $code, not 2: $(tail -3 "$TMP/bad.out")"
grep -q "$PERM" "$TMP/bad.out" || fail run_tampered "ptsurg run did not name $PERM: $(tail -3 "$TMP/bad.out")"
[ ! -e "$TMP/bad" ] || fail run_tampered "ptsurg run wrote --out"
grep -q "started plant" "$TMP/bad.out" && fail run_tampered "a service was started"
CPERM="$KS/enclaves/console/permissions.p7s"
sed -i 's#<topic>ptsurg/alarm_ack</topic>#<topic>ptsurg/safety_command</topic>#' "$CPERM"
PTSURG_SECURITY="$KS" "$PTSURG" alarms --live --once "${DDS[@]}" --timeout-s 0.5 >"$TMP/console.out" 2>&1 </dev/null
code=$?
[ $code -eq 2 ] || fail console "ptsurg alarms with a tampered console permissions file exited $code, not 2"
grep -q "$CPERM" "$TMP/console.out" || fail console "ptsurg alarms did not name $CPERM: $(cat "$TMP/console.out")"
"$PTSURG" alarms --live --once "${DDS[@]}" --timeout-s 0.5 >"$TMP/console2.out" 2>&1 </dev/null
code=$?
[ $code -eq 2 ] || fail console "ptsurg alarms without a security choice exited $code, not 2"
grep -q -- "--security" "$TMP/console2.out" || fail console "no hint about --security: $(cat "$TMP/console2.out")"

# --- run is secured by default -----------------------------------------------------
"$PTSURG" run "$SCENARIO" --set sim.duration_s=0.5 "${DDS[@]}" --no-plots --out "$TMP/run" >"$TMP/run.out" 2>&1 \
  || fail default "ptsurg run failed: $(tail -5 "$TMP/run.out")"
grep -q "secured with a keystore made for this run" "$TMP/run.out" || fail default "run did not say it was secured"
made=$(sed -n 's/.*made for this run: \([^ ]*\) .*/\1/p' "$TMP/run.out" | head -1)
[ -n "$made" ] && [ ! -e "$made" ] || fail default "the run's keystore '$made' was not removed"
grep -q '"security": true' "$TMP/run/metrics.json" 2>/dev/null || fail default "metrics.json does not record security on"
grep -q "secured as identity 'plant'" "$TMP/run/logs/plant.log" 2>/dev/null || fail default "plant.log: not secured as plant"
ls "$TMP/run/logs" | grep -q -i key && fail default "a key file was copied into the outputs"

"$PTSURG" run "$SCENARIO" --set sim.duration_s=0.5 "${DDS[@]}" --security off --no-plots --out "$TMP/open" \
  >"$TMP/open.out" 2>&1 || fail off "ptsurg run --security off failed: $(tail -5 "$TMP/open.out")"
grep -q "warning: DDS-Security OFF" "$TMP/open.out" || fail off "no warning for --security off"
grep -q '"security": false' "$TMP/open/metrics.json" 2>/dev/null || fail off "metrics.json does not record security off"

if [ $failures -gt 0 ]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "security CLI: ok"
