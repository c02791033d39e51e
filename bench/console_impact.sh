#!/usr/bin/env bash
# Does the loop notice `ptsurg console`? One realtime run of the step scenario
# without the console, then one with the console attached and two event streams
# open (curl reading /api/events, as two browsers would), side by side: the
# plant's loop latency and missed periods, and the console's CPU over the run.
# Reports, never enforces. Start DDS in a private namespace on a shared host:
#   /work/tools/isolated bench/console_impact.sh --build build [--duration-s 10] [--domain 173]
set -euo pipefail

BUILD=build
DURATION=10
DOMAIN=173
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD=$2; shift 2 ;;
    --duration-s) DURATION=$2; shift 2 ;;
    --domain) DOMAIN=$2; shift 2 ;;
    *) echo "console_impact.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PTSURG=$BUILD/cli/ptsurg
SCENARIO=$ROOT/deploy/scenarios/step.yaml
DDS=(--domain "$DOMAIN" --profile ptsurg_test --qos-file "$ROOT/deploy/qos/ptsurg_qos.xml")
TMP=$(mktemp -d)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$TMP"
}
trap cleanup EXIT

cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
run() {  # name
  "$PTSURG" run "$SCENARIO" --clock realtime --set sim.duration_s="$DURATION" "${DDS[@]}" --no-plots --out "$TMP/$1" \
    >"$TMP/$1.log" 2>&1
  grep -o "loop latency p50.*" "$TMP/$1.log" || tail -3 "$TMP/$1.log"
}

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "without console: $(run without)"

"$PTSURG" console --listen 127.0.0.1:0 "${DDS[@]}" --scenario "$SCENARIO" >"$TMP/console.log" 2>&1 &
CONSOLE=$!
PIDS+=("$CONSOLE")
for _ in $(seq 100); do grep -q "open http" "$TMP/console.log" && break; sleep 0.1; done
URL=$(grep -oE "http://127\.0\.0\.1:[0-9]+" "$TMP/console.log" | head -1)
for i in 1 2; do
  curl -sN "$URL/api/events" >"$TMP/stream$i.txt" &
  PIDS+=("$!")
done
sleep 1
T0=$(cpu_ticks "$CONSOLE")
W0=$(date +%s.%N)
WITH=$(run with)
T1=$(cpu_ticks "$CONSOLE")
W1=$(date +%s.%N)
echo "with console:    $WITH"
HZ=$(getconf CLK_TCK)
awk -v t="$((T1 - T0))" -v hz="$HZ" -v w0="$W0" -v w1="$W1" \
  'BEGIN { printf "console CPU over the run: %.2f s of %.1f s wall (%.1f %% of one core)\n", t / hz, w1 - w0, 100 * t / hz / (w1 - w0) }'
echo "event stream bytes received: $(wc -c <"$TMP/stream1.txt"), $(wc -c <"$TMP/stream2.txt")"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
