#!/usr/bin/env bash
# The main job, from a bare machine: install the Debian packages, build, and run
# the default scenario (the paper's section 4.2 step test). Writes out/<name>/.
#   bash deploy/main.sh [SCENARIO.yaml] [extra ptsurg flags…]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

bash deploy/install.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build --target ptsurg -j"$(nproc)"

scenario="${1:-deploy/scenarios/step.yaml}"
shift || true
name="$(basename "$scenario" .yaml)"
out="out/$name"
build/cli/ptsurg compare "$scenario" --out "$out" --force "$@"
echo
echo "Report: $out/comparison.json, per controller $out/{ptftc,smc,pid}/{trace.csv,metrics.json,*.png}"
