#!/usr/bin/env bash
# `ptsurg sim` and `ptsurg compare` outputs against design.md's output contract:
# trace.csv (header = the column list documented in core/sim/simulator.hpp, one
# row per control step), metrics.json (valid JSON with every contract key),
# the PNG plots, --force replacement, the gnuplot-missing warning, and exit 3
# with no output when the simulation diverges.
#
# Usage: bash test_sim_outputs.sh <path-to-ptsurg> <repo-root>
set -u

PTSURG=${1:?usage: test_sim_outputs.sh <path-to-ptsurg> <repo-root>}
ROOT=${2:?usage: test_sim_outputs.sh <path-to-ptsurg> <repo-root>}
SCENARIO="$ROOT/deploy/scenarios/step.yaml"

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

failures=0
fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}

# One actuator fault so that metrics.json has a non-empty "faults" list.
FAULT='channels.actuator_fault_nm=[{onset_s: 0.5, offset: 0.1}, {onset_s: 0.5, offset: 0.1}]'

# --- sim -----------------------------------------------------------------------
RUN="$TMP/run"
"$PTSURG" sim "$SCENARIO" --set sim.duration_s=1 --set "$FAULT" --out "$RUN" >"$TMP/stdout" 2>"$TMP/stderr"
rc=$?
[ "$rc" -eq 0 ] || fail sim "exit code $rc: $(cat "$TMP/stderr")"

for f in trace.csv metrics.json scenario.yaml; do
  [ -s "$RUN/$f" ] || fail sim "$f missing or empty"
done

python3 - "$RUN" "$ROOT/core/sim/simulator.hpp" <<'EOF' || fail sim "trace.csv / metrics.json checks failed"
import csv, json, math, re, sys

run, header_file = sys.argv[1], sys.argv[2]
ok = True
def check(cond, what):
    global ok
    if not cond:
        print("  check failed:", what, file=sys.stderr)
        ok = False

# The column list documented above trace_columns() in simulator.hpp.
text = open(header_file, encoding="utf-8").read()
block = text.split("column names, in order:", 1)[1].split("Baselines", 1)[0]
block = " ".join(line.strip().lstrip("/").strip() for line in block.splitlines())
block = re.sub(r"\([^)]*\)", "", block).strip().rstrip(".")
documented = [c.strip() for c in block.split(",") if c.strip()]

with open(f"{run}/trace.csv", newline="") as f:
    rows = list(csv.reader(f))
header, data = rows[0], rows[1:]
check(header == documented, f"trace.csv header {header} != simulator.hpp list {documented}")

m = json.load(open(f"{run}/metrics.json"))
dt, duration = m.get("dt_s"), m.get("duration_s")
check(dt == 0.001 and duration == 1, f"dt_s {dt}, duration_s {duration}")
expected_rows = round(duration / dt)
check(len(data) == expected_rows, f"{len(data)} rows, expected {expected_rows} (1/dt)")
check(m.get("steps") == expected_rows, f"steps {m.get('steps')} != {expected_rows}")
check(all(len(r) == len(header) for r in data), "a row with the wrong number of fields")
t = [float(r[0]) for r in data]
check(t[0] == 0.0 and all(abs(t[k] - k * dt) < 1e-9 for k in range(len(t))), "t_s is not k*dt")
check(all(math.isfinite(float(v)) for r in data for v in r), "non-finite value in trace.csv")

def has(obj, path):
    for key in path.split("."):
        if not isinstance(obj, dict) or key not in obj:
            return False
        obj = obj[key]
    return True

contract = ["scenario", "controller", "dt_s", "duration_s", "steps",
            "settling_time_s.max", "settling_time_s.mean", "settling_time_s.per_event",
            "tracking.rms_rad", "tracking.max_abs_after_transient_rad",
            "effort.rms", "effort.integral_u2",
            "observer.state_rms_error", "observer.sensor_fault_rms_error",
            "faults", "prescribed_time", "runtime.wall_s", "runtime.us_per_step"]
for key in contract:
    check(has(m, key), f"metrics.json lacks {key}")
check(m.get("scenario") == "step" and m.get("controller") == "ptftc", "scenario/controller names")
for key in ["tracking.rms_rad", "tracking.max_abs_after_transient_rad", "effort.rms",
            "observer.sensor_fault_rms_error"]:
    obj = m
    for k in key.split("."):
        obj = obj.get(k, {}) if isinstance(obj, dict) else {}
    check(isinstance(obj, list) and len(obj) == 2, f"{key} is not a list of 2")
for e in m["settling_time_s"]["per_event"]:
    check(all(k in e for k in ("t_s", "settling_time_s", "settled")), f"per_event entry {e}")
check(len(m["faults"]) > 0, "no fault recorded for the injected actuator fault")
for f in m["faults"]:
    check(all(k in f for k in ("kind", "onset_s", "recovery_time_s", "detection_latency_s")),
          f"faults entry {f}")
check(len(m["prescribed_time"]) > 0, "no prescribed_time entry")
for p in m["prescribed_time"]:
    check(all(k in p for k in ("t0", "kind", "tp_s", "error_at_tp")), f"prescribed_time entry {p}")
check(m["runtime"]["wall_s"] > 0 and m["runtime"]["us_per_step"] > 0, "runtime not filled in")
sys.exit(0 if ok else 1)
EOF

png_ok() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }

if command -v gnuplot >/dev/null; then
  for f in tracking error control states sensor_fault; do
    png_ok "$RUN/$f.png" || fail sim "$f.png missing or not a PNG"
  done
  [ ! -s "$TMP/stderr" ] || fail sim "unexpected stderr: $(cat "$TMP/stderr")"
else
  grep -q "warning: gnuplot not found" "$TMP/stderr" || fail sim "no warning about missing gnuplot"
fi

# --- --force replaces an earlier output ------------------------------------------
"$PTSURG" sim "$SCENARIO" --set sim.duration_s=0.5 --no-plots --out "$RUN" >/dev/null 2>&1
[ $? -eq 2 ] || fail force "existing DIR without --force was not refused"
"$PTSURG" sim "$SCENARIO" --set sim.duration_s=0.5 --no-plots --force --out "$RUN" >/dev/null 2>"$TMP/stderr" ||
  fail force "--force run failed: $(cat "$TMP/stderr")"
python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["steps"] != 500)' "$RUN/metrics.json" ||
  fail force "metrics.json was not replaced"
[ ! -e "$RUN/tracking.png" ] || fail force "files of the previous output survived the replacement"
ls -A "$TMP" | grep -q 'ptsurg-' && fail force "staging directory left behind: $(ls -A "$TMP")"

# --- gnuplot missing: one warning line, csv and json still written ------------------
NOPLOT="$TMP/noplot"
# (also a scenario name that needs JSON escaping: quote, backslash, tab, non-ASCII)
env PATH=/nonexistent "$PTSURG" sim "$SCENARIO" --set sim.duration_s=0.2 --set 'name="q\"b\\s\tt θ"' \
  --out "$NOPLOT" >/dev/null 2>"$TMP/stderr"
rc=$?
[ "$rc" -eq 0 ] || fail no-gnuplot "exit code $rc"
[ "$(wc -l <"$TMP/stderr")" -eq 1 ] && grep -q '^ptsurg: warning: gnuplot not found' "$TMP/stderr" ||
  fail no-gnuplot "expected one warning line, got: $(cat "$TMP/stderr")"
[ -s "$NOPLOT/trace.csv" ] && [ -s "$NOPLOT/metrics.json" ] || fail no-gnuplot "csv/json not written"
ls "$NOPLOT"/*.png >/dev/null 2>&1 && fail no-gnuplot "PNG files written without gnuplot"
python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["scenario"] != "q\"b\\s\tt θ")' \
  "$NOPLOT/metrics.json" || fail json-escaping "scenario name did not survive JSON escaping"

# --- divergence: exit 3, one line, no output ------------------------------------------
DIV="$TMP/diverged"
"$PTSURG" sim "$SCENARIO" --controller pid --set sim.duration_s=1 --set 'channels.u_max_nm=[1e9, 1e9]' \
  --set controller.pid.kp=1e9 --out "$DIV" >"$TMP/stdout" 2>"$TMP/stderr"
rc=$?
[ "$rc" -eq 3 ] || fail diverged "exit code $rc, expected 3 (stderr: $(cat "$TMP/stderr"))"
[ "$(wc -l <"$TMP/stderr")" -eq 1 ] && grep -q '^ptsurg: error: simulation diverged: ' "$TMP/stderr" ||
  fail diverged "stderr: $(cat "$TMP/stderr")"
[ ! -e "$DIV" ] || fail diverged "--out exists after divergence"

# --- compare ---------------------------------------------------------------------------
CMP="$TMP/compare"
"$PTSURG" compare "$SCENARIO" --set sim.duration_s=1 --set "$FAULT" --out "$CMP" >"$TMP/stdout" 2>"$TMP/stderr"
rc=$?
[ "$rc" -eq 0 ] || fail compare "exit code $rc: $(cat "$TMP/stderr")"
for c in ptftc ptftc-nolearn smc pid; do
  [ -s "$CMP/$c/trace.csv" ] && [ -s "$CMP/$c/metrics.json" ] || fail compare "$c outputs missing"
  if command -v gnuplot >/dev/null; then png_ok "$CMP/$c/tracking.png" || fail compare "$c/tracking.png"; fi
done
python3 - "$CMP" <<'EOF' || fail compare "comparison.json checks failed"
import json, sys
d = sys.argv[1]
c = json.load(open(f"{d}/comparison.json"))
ok = c.get("controllers") == ["ptftc", "ptftc-nolearn", "smc", "pid"]
for name in ("ptftc", "ptftc-nolearn", "smc", "pid"):
    m = json.load(open(f"{d}/{name}/metrics.json"))
    ok = ok and m["controller"] == name and name in c["summary"]
    ok = ok and c["summary"][name]["settling_time_max_s"] == m["settling_time_s"]["max"]
    f = json.load(open(f"{d}/{name}/fault_free_metrics.json"))
    ok = ok and c["summary"][name]["fault_free"]["settling_time_max_s"] == f["settling_time_s"]["max"]
for name in ("smc", "pid"):
    r = c["ratios_vs_proposed"][name]
    ok = ok and all(k in r for k in ("settling_time_max", "settling_time_mean", "settling_time_max_fault_free",
                                     "settling_time_mean_fault_free", "effort_rms", "integral_u2"))
sys.exit(0 if ok else 1)
EOF
for word in "settling max, faults on" "settling max, fault-free" "effort rms" "integral" "recovery" "tracking rms" "ratio" ptftc smc pid; do
  grep -q "$word" "$TMP/stdout" || fail compare "table lacks '$word'"
done

if [ "$failures" -eq 0 ]; then echo "all output checks passed"; fi
[ "$failures" -eq 0 ]
