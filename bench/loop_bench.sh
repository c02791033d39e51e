#!/usr/bin/env bash
# The DDS loop benchmark (docs/performance.md, "The DDS loop"): one command that
# runs, one after the other on this host,
#
#   1. `ptsurg run step.yaml --clock realtime`: the four-process loop at 1 kHz for
#      the scenario's 30 s; the plant's loop latency (measurement k written ->
#      command k received) p50/p99/max, missed periods and missed commands, from
#      metrics.json ("dds"."realtime")
#   2. `ptsurg_pingpong`: the raw Fast DDS round trip between two processes at the
#      same rate and for as long, over the same participant profile and the loop
#      topics' endpoint QoS (deploy/qos/ptsurg_qos.xml); then, to show where the
#      loop's time goes, with --handoff (the pong answers from a thread woken
#      through a StepMailbox, as the services do) and with --handoff
#      --listeners 2 (two more processes read both topics, as the supervisor
#      and the recorder read every loop topic)
#   3. `ptsurg run step.yaml --clock lockstep`, --lockstep-runs times: steps per
#      second (30 000 steps / the run's wall time, metrics.json "runtime")
#
# With --security, steps 1 and 3 are run twice, open and secured (DDS-Security with a
# keystore made by `ptsurg security init` for the benchmark, docs/security.md), and
# the table has both; without it the loop runs open (`--security off`), as the
# figures in docs/performance.md before DDS-Security were measured.
#
# and prints the table: the loop against its raw floor (1.5 x the ping-pong round
# trip: three hops against two), and lockstep against 5x real time. The targets
# are reported, never enforced: the exit code is 0 whether they are met or not,
# 1 if a run failed, 2 on a bad option.
#
# Usage: bench/loop_bench.sh [--build DIR] [--profile ptsurg_shm|ptsurg_udp|ptsurg_test]
#          [--domain N] [--scenario FILE] [--qos-file FILE] [--lockstep-runs N] [--rt-priority N]
#          [--skip-realtime] [--skip-lockstep] [--security] [--keep DIR]
#   --qos-file FILE  Fast DDS XML profiles (default deploy/qos/ptsurg_qos.xml), e.g. an older
#                    version to compare: git show REV:deploy/qos/ptsurg_qos.xml > /tmp/old.xml
#   --rt-priority N  SCHED_FIFO for the realtime loop and the ping-pong (needs the privilege)
#   --keep DIR       keep the runs' outputs (metrics.json, logs, ping-pong JSON) in DIR
# Needs: a build with DDS (ptsurg, the services, bench/dds/ptsurg_pingpong), python3.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
profile="ptsurg_shm"
domain=90
scenario="$here/deploy/scenarios/step.yaml"
qos="$here/deploy/qos/ptsurg_qos.xml"
lockstep_runs=3
rt_priority=0
do_realtime=1
do_lockstep=1
do_security=0
keep=""

die() { echo "loop_bench.sh: error: $*" >&2; exit "${2:-2}"; }
need_value() { [ $# -ge 2 ] && [ -n "$2" ] || die "$1 needs a value (see the header of bench/loop_bench.sh)"; }

while [ $# -gt 0 ]; do
  case "$1" in
    --build) need_value "$@"; build="$2"; shift 2 ;;
    --profile) need_value "$@"; profile="$2"; shift 2 ;;
    --domain) need_value "$@"; domain="$2"; shift 2 ;;
    --scenario) need_value "$@"; scenario="$2"; shift 2 ;;
    --qos-file) need_value "$@"; qos="$2"; shift 2 ;;
    --lockstep-runs) need_value "$@"; lockstep_runs="$2"; shift 2 ;;
    --rt-priority) need_value "$@"; rt_priority="$2"; shift 2 ;;
    --skip-realtime) do_realtime=0; shift ;;
    --skip-lockstep) do_lockstep=0; shift ;;
    --security) do_security=1; shift ;;
    --keep) need_value "$@"; keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
case "$profile" in ptsurg_shm|ptsurg_udp|ptsurg_test) ;; *) die "--profile must be ptsurg_shm, ptsurg_udp or ptsurg_test (got '$profile')" ;; esac
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 231 ] || die "--domain must be an integer in [0, 231] (got '$domain'; the ping-pong uses N+1)"
[[ "$lockstep_runs" =~ ^[0-9]+$ ]] && [ "$lockstep_runs" -ge 1 ] || die "--lockstep-runs must be a whole number >= 1 (got '$lockstep_runs')"
[[ "$rt_priority" =~ ^[0-9]+$ ]] && [ "$rt_priority" -le 99 ] || die "--rt-priority must be an integer in [0, 99] (got '$rt_priority')"
[ -f "$scenario" ] || die "--scenario: no file '$scenario'"
[ -f "$qos" ] || die "--qos-file: no file '$qos'"
ptsurg="$build/cli/ptsurg"
pingpong="$build/bench/dds/ptsurg_pingpong"
[ -x "$ptsurg" ] || die "no $ptsurg: build first (cmake --build $build), or give --build DIR"
[ -x "$pingpong" ] || die "no $pingpong: build with DDS (PTSURG_WITH_DDS=ON, PTSURG_BUILD_BENCH=ON)"
command -v python3 >/dev/null || die "python3 is needed to read metrics.json (apt-get install python3)"

work="$(mktemp -d /tmp/ptsurg-loop-bench-XXXXXX)"
cleanup() { if [ -n "$keep" ]; then mkdir -p "$keep" && cp -r "$work"/. "$keep"/; fi; rm -rf "$work"; }
trap cleanup EXIT

load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
if [ "$do_security" = 1 ]; then
  "$ptsurg" security init "$work/keystore" > "$work/keystore.log" 2>&1 || { cat "$work/keystore.log" >&2; die "ptsurg security init failed" 1; }
fi
run_dds() {  # clock out-dir [extra ptsurg options]
  local clock="$1" out="$2"
  shift 2
  "$ptsurg" run "$scenario" --clock "$clock" --security off --profile "$profile" --qos-file "$qos" --domain "$domain" \
    --no-plots --out "$out" "$@" > "$out.log" 2>&1 || { cat "$out.log" >&2; die "ptsurg run --clock $clock failed" 1; }
}
pingpong_run() {  # name [extra options]
  local name="$1"
  shift
  "$pingpong" --profile "$profile" --qos-file "$qos" --domain "$((domain + 1))" --rate-hz "$rate_hz" \
    --duration-s "$duration_s" --rt-priority "$rt_priority" --json "$work/$name.json" "$@" > "$work/$name.log" 2>&1 ||
    { cat "$work/$name.log" >&2; die "ptsurg_pingpong $* failed" 1; }
}
if [ "$do_realtime" = 1 ]; then
  echo "loop_bench: realtime loop (30 s) ..." >&2
  run_dds realtime "$work/realtime" --rt-priority "$rt_priority"
  if [ "$do_security" = 1 ]; then
    echo "loop_bench: realtime loop, secured (30 s) ..." >&2
    run_dds realtime "$work/realtime_secured" --rt-priority "$rt_priority" --security "$work/keystore"
  fi
  rate_hz="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["dds"]["realtime"]["rate_hz"])' \
             "$work/realtime/metrics.json")"
  duration_s="$(python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print(m["steps"]*m["dt_s"])' \
                "$work/realtime/metrics.json")"
  echo "loop_bench: ping-pong (${duration_s} s) ..." >&2
  pingpong_run pingpong
  echo "loop_bench: ping-pong with the hand-off (${duration_s} s) ..." >&2
  pingpong_run pingpong_handoff --handoff
  echo "loop_bench: ping-pong with the hand-off and 2 listeners (${duration_s} s) ..." >&2
  pingpong_run pingpong_fanout --handoff --listeners 2
fi
if [ "$do_lockstep" = 1 ]; then
  for i in $(seq 1 "$lockstep_runs"); do
    echo "loop_bench: lockstep run $i of $lockstep_runs ..." >&2
    run_dds lockstep "$work/lockstep$i"
    if [ "$do_security" = 1 ]; then
      echo "loop_bench: lockstep run $i of $lockstep_runs, secured ..." >&2
      run_dds lockstep "$work/lockstep_secured$i" --security "$work/keystore"
    fi
  done
fi
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$work" "$do_realtime" "$do_lockstep" "$lockstep_runs" "$profile" "$load_before" "$load_after" \
  "$rt_priority" "$qos" "$do_security" <<'EOF'
import json, os, statistics, sys
work, do_rt, do_ls, runs, profile, load_before, load_after, prio, qos, do_sec = sys.argv[1:]
sched = f"SCHED_FIFO {prio}" if prio != "0" else "normal scheduling"
print(f"ptsurg DDS loop benchmark: profile {profile} of {qos}, {sched}, {os.cpu_count()} CPUs, "
      f"load average {load_before} before, {load_after} after")
rows = []
def row(what, value, target="", met=""):
    rows.append((what, value, target, met))
def yes(ok): return "met" if ok else "NOT met"
if do_rt == "1":
    m = json.load(open(os.path.join(work, "realtime", "metrics.json")))
    rt = m["dds"]["realtime"]
    lat = rt["loop_latency_us"]
    pp = json.load(open(os.path.join(work, "pingpong.json")))
    trip = pp["round_trip_us"]
    floor = 1.5 * trip["p50"]
    ratio = lat["p50"] / floor if floor > 0 else float("inf")
    row("loop latency p50 / p99 / max (us)", f"{lat['p50']:.1f} / {lat['p99']:.1f} / {lat['max']:.1f}")
    row("loop: steps, missed periods, missed commands",
        f"{rt['steps']}, {rt['missed_periods']}, {rt['missed_commands']}", "0 missed periods",
        yes(rt["missed_periods"] == 0))
    row("release jitter mean / p99 / max (us)",
        f"{rt['jitter_us']['mean']:.1f} / {rt['jitter_us']['p99']:.1f} / {rt['jitter_us']['max']:.1f}")
    row("ping-pong round trip p50 / p99 / max (us)", f"{trip['p50']:.1f} / {trip['p99']:.1f} / {trip['max']:.1f}")
    row("ping-pong: exchanges, missed, missed periods",
        f"{pp['exchanges']}, {pp['missed']}, {pp['missed_periods']}")
    for name, what in (("pingpong_handoff", "ping-pong, hand-off"),
                       ("pingpong_fanout", "ping-pong, hand-off + 2 listeners")):
        d = json.load(open(os.path.join(work, name + ".json")))
        t = d["round_trip_us"]
        row(f"{what}: p50 / p99 / max (us), missed",
            f"{t['p50']:.1f} / {t['p99']:.1f} / {t['max']:.1f}, {d['missed']}")
    if do_sec == "1":
        ms = json.load(open(os.path.join(work, "realtime_secured", "metrics.json")))
        rts = ms["dds"]["realtime"]
        ls = rts["loop_latency_us"]
        row("SECURED loop latency p50 / p99 / max (us)", f"{ls['p50']:.1f} / {ls['p99']:.1f} / {ls['max']:.1f}")
        row("SECURED loop: steps, missed periods, missed commands",
            f"{rts['steps']}, {rts['missed_periods']}, {rts['missed_commands']}", "0 missed periods",
            yes(rts["missed_periods"] == 0))
        row("SECURED / open loop latency p50", f"{ls['p50'] / lat['p50']:.2f}")
    row("raw floor of the loop = 1.5 x round trip p50 (us)", f"{floor:.1f}")
    row("loop p50 / floor", f"{ratio:.2f}", "<= 1.30", yes(ratio <= 1.3))
if do_ls == "1":
    rates, us = [], []
    for i in range(1, int(runs) + 1):
        m = json.load(open(os.path.join(work, f"lockstep{i}", "metrics.json")))
        rates.append(m["steps"] / m["runtime"]["wall_s"])
        us.append(m["runtime"]["us_per_step"])
        dt = m["dt_s"]
    rate = statistics.median(rates)
    factor = rate * dt
    row(f"lockstep steps/s (median of {runs}: " + ", ".join(f"{r:.0f}" for r in rates) + ")", f"{rate:.0f}")
    row("lockstep us per step (median)", f"{statistics.median(us):.1f}")
    row("lockstep real-time factor", f"{factor:.2f}x", ">= 5x", yes(factor >= 5.0))
    if do_sec == "1":
        srates = []
        for i in range(1, int(runs) + 1):
            m = json.load(open(os.path.join(work, f"lockstep_secured{i}", "metrics.json")))
            srates.append(m["steps"] / m["runtime"]["wall_s"])
        srate = statistics.median(srates)
        row(f"SECURED lockstep steps/s (median of {runs}: " + ", ".join(f"{r:.0f}" for r in srates) + ")",
            f"{srate:.0f}")
        row("SECURED lockstep real-time factor", f"{srate * dt:.2f}x", ">= 5x", yes(srate * dt >= 5.0))
w = max(len(r[0]) for r in rows)
v = max(len(r[1]) for r in rows)
t = max(len(r[2]) for r in rows)
print(f"| {'figure'.ljust(w)} | {'value'.rjust(v)} | {'target'.ljust(t)} | status  |")
print(f"|-{'-' * w}-|-{'-' * v}:|-{'-' * t}-|---------|")
for what, value, target, met in rows:
    print(f"| {what.ljust(w)} | {value.rjust(v)} | {target.ljust(t)} | {met.ljust(7)} |")
EOF
