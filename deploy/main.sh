#!/usr/bin/env bash
# The main job, from a bare machine: install the Debian packages, build, and run
# the default scenario (the paper's section 4.2 step test) as four Fast DDS
# services (plant, estimator, controller, supervisor) in separate processes on
# this host, in lockstep. Writes out/<name>/.
#   bash deploy/main.sh [SCENARIO.yaml] [extra `ptsurg run` flags, e.g. --clock realtime]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

bash deploy/install.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build --target ptsurg ptsurg-plant ptsurg-estimator ptsurg-controller ptsurg-supervisor \
  -j"$(nproc)"

scenario="${1:-deploy/scenarios/step.yaml}"
shift || true
name="$(basename "$scenario" .yaml)"
mkdir -p out
out="out/$name"
build/cli/ptsurg run "$scenario" --out "$out" --force "$@"
echo
echo "Report: $out/metrics.json, $out/trace.csv, plots $out/*.png, service logs $out/logs/"
echo "Side-by-side with the baselines (single process): build/cli/ptsurg compare $scenario --out $out-compare"
