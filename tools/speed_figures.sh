#!/usr/bin/env bash
# The DEM kernel's speed figures of docs/dem.md#speed in one go: the default scene (three
# rounds), the 2 mm drum and the stiff case (two rounds each), every round with one pinned
# 1-thread run per CPU (1@0, 1@1), a 2-thread run and two independent 1-thread runs (i2).
# drumsim_bench prints the cross-core round trip before and after each case and, per case, the
# fastest 2-thread run against the mean of the CPUs' fastest pinned runs.
#
#   tools/speed_figures.sh [drumsim_bench binary, default build/bench/drumsim_bench]
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build/bench/drumsim_bench}
[ -x "$b" ] || { echo "no $b: build first (cmake --build build)" >&2; exit 2; }
round=1@0,1@1,2,i2
echo "# $(date -u '+%Y-%m-%d %H:%M:%S') UTC, commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')," \
     "load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "## default scene: $b --seconds 1 --threads $round x3"
"$b" --seconds 1 --threads "$round,$round,$round" | grep -v '^{'
echo "## 2 mm tablets: $b --seconds 0.2 --set tablets.diameter=0.002 --threads $round x2"
"$b" --seconds 0.2 --set tablets.diameter=0.002 --threads "$round,$round" | grep -v '^{'
echo "## stiff, E = 32 MPa: $b --seconds 0.1 --set material.{tablet,wall}.youngs_modulus=3.2e7" \
     "--threads $round x2"
"$b" --seconds 0.1 --set material.tablet.youngs_modulus=3.2e7 \
  --set material.wall.youngs_modulus=3.2e7 --threads "$round,$round" | grep -v '^{'
