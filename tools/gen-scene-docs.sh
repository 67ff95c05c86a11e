#!/usr/bin/env bash
# Regenerates docs/scene-format.md from the schema compiled into drumsim (single source of truth).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/src/cli/drumsim}
{
  cat docs/scene-format.head.md
  "$bin" schema
} > docs/scene-format.md.tmp && mv docs/scene-format.md.tmp docs/scene-format.md
