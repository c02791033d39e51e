#!/usr/bin/env bash
# The periodic stall on the UDP path (issue 10; docs/performance.md, "The UDP
# path"): the four services each in its own network namespace (own loopback, own
# /dev/shm, own hostname, a veth on a bridge), on the ptsurg_udp profile with
# --peer, realtime at 1 kHz; the plant's commands missed (no ActuatorCommand k
# within 0.9 T_s of step k's release), per second of the run and by phase within
# the second (10 bins of 100 ms): a stall that recurs once per second puts its
# misses into one phase bin, load from other processes spreads them.
#
# Usage: bench/udp_stall.sh [--build DIR] [--qos-file FILE] [--duration S] [--domain N]
#          [--keep DIR] [--rt-priority N]
#   --qos-file FILE  Fast DDS XML profiles (default deploy/qos/ptsurg_qos.xml), e.g. the old
#                    version: git show REV:deploy/qos/ptsurg_qos.xml > /tmp/old.xml
#   --keep DIR       keep the services' logs in DIR
# Needs root (network namespaces), iproute2, a build with the services, python3.
# Runs in its own mount and network namespace: the bridge, the namespaces and their
# /dev/shm go with it, also on a failure or Ctrl-C.
# Exit 0 when the run completed (the misses are reported, not judged), 1 if a
# service failed, 2 on a bad option.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
qos="$here/deploy/qos/ptsurg_qos.xml"
duration=10
domain=93
keep=""
rt_priority=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --qos-file) qos="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    --rt-priority) rt_priority="$2"; shift 2 ;;
    -h|--help) sed -n 2,20p "$0"; exit 0 ;;
    *) echo "udp_stall.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$duration" =~ ^[0-9]+$ && "$duration" -ge 2 ]] || { echo "udp_stall.sh: --duration must be an integer >= 2 (got '$duration')" >&2; exit 2; }
[[ -f "$qos" ]] || { echo "udp_stall.sh: --qos-file '$qos': no such file" >&2; exit 2; }
for s in plant estimator controller supervisor; do
  [[ -x "$build/services/bin/ptsurg-$s" ]] || { echo "udp_stall.sh: $build/services/bin/ptsurg-$s not built" >&2; exit 2; }
done
[[ "$(id -u)" == 0 ]] || { echo "udp_stall.sh: needs root (network namespaces)" >&2; exit 2; }

# Re-run inside a private mount + network namespace: everything below dies with it.
if [[ -z "${PTSURG_UDP_STALL_INNER:-}" ]]; then
  export PTSURG_UDP_STALL_INNER=1
  exec unshare --net --mount --fork bash -c 'mount --make-rprivate / && mount -t tmpfs tmpfs /run && exec "$@"' \
    udp_stall "$0" --build "$build" --qos-file "$qos" --duration "$duration" --domain "$domain" \
    --rt-priority "$rt_priority" ${keep:+--keep "$keep"}
fi

work="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for h in plant estimator controller supervisor; do ip netns del "ns_$h" 2>/dev/null || true; done
  if [[ -n "$keep" ]]; then mkdir -p "$keep" && cp "$work"/*.log "$keep"/ 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

ip link set lo up
ip link add br0 type bridge
ip link set br0 up
declare -A addr=([plant]=10.77.0.1 [estimator]=10.77.0.2 [controller]=10.77.0.3 [supervisor]=10.77.0.4)
i=0
for h in plant estimator controller supervisor; do
  i=$((i + 1))
  ip netns add "ns_$h"
  ip link add "v$i" type veth peer name "v${i}p"
  ip link set "v${i}p" netns "ns_$h"
  ip link set "v$i" master br0 up
  ip -n "ns_$h" link set lo up
  ip -n "ns_$h" addr add "${addr[$h]}/24" dev "v${i}p"
  ip -n "ns_$h" link set "v${i}p" up
done

scenario="$here/deploy/scenarios/step.yaml"
for h in supervisor estimator controller plant; do
  args=(--config "$scenario" --set "sim.duration_s=$duration" --domain "$domain" --clock realtime
        --qos-file "$qos" --profile ptsurg_udp --startup-timeout-s 30 --log-level info)
  for o in plant estimator controller supervisor; do [[ "$o" == "$h" ]] || args+=(--peer "${addr[$o]}"); done
  [[ "$rt_priority" -gt 0 ]] && args+=(--rt-priority "$rt_priority")
  [[ "$h" == plant ]] && args+=(--require estimator,controller,supervisor)
  [[ "$h" == supervisor ]] && args+=(--journal "$work/alarms.sqlite")
  ip netns exec "ns_$h" unshare --uts bash -c 'hostname "$1" && mount -t tmpfs tmpfs /dev/shm && shift && exec "$@"' \
    run "$h" "$build/services/bin/ptsurg-$h" "${args[@]}" >"$work/$h.log" 2>&1 &
  pids+=($!)
done

plant_pid="${pids[3]}"
rc=0
wait "$plant_pid" || rc=$?
sleep 1
for p in "${pids[@]:0:3}"; do wait "$p" 2>/dev/null || true; done
if [[ "$rc" != 0 ]]; then
  echo "udp_stall.sh: the plant exited with $rc; its log:" >&2
  tail -20 "$work/plant.log" >&2
  exit 1
fi

python3 - "$work/plant.log" "$duration" <<'EOF'
import re, sys
log, duration = open(sys.argv[1]).read(), int(sys.argv[2])
m = re.search(r"commands missed at steps \((\d+) steps, first (\d+) ranges\): (.*)", log)
steps = []
if m:
    for r in m.group(3).split():
        a, _, b = r.partition("-")
        steps += range(int(a), int(b or a) + 1)
per_s = [0] * duration
phase = [0] * 10
bursts = []  # (first step, length)
for k in steps:
    per_s[min(k // 1000, duration - 1)] += 1
    phase[(k % 1000) // 100] += 1
    if bursts and bursts[-1][0] + bursts[-1][1] == k:
        bursts[-1][1] += 1
    else:
        bursts.append([k, 1])
lat = re.search(r"loop latency .*", log)
print(f"UDP over 4 namespaces, realtime 1 kHz, {duration} s: {len(steps)} commands missed in {len(bursts)} bursts"
      + (f" (only the first {m.group(2)} ranges listed by the plant)" if m and int(m.group(2)) >= 5000 else ""))
print("per second:        " + " ".join(f"{n:3d}" for n in per_s))
print("phase (100 ms bins):" + " ".join(f"{n:3d}" for n in phase))
print("bursts (step+len): " + " ".join(f"{a}+{n}" for a, n in bursts[:40]))
if lat:
    print(lat.group(0))
EOF
