#!/usr/bin/env bash
# The main job on the bundled data: set up .venv, install, reproduce Table 3 of the paper.
set -euo pipefail
cd "$(dirname "$0")"
scripts/venv.sh
.venv/bin/rollover table3 --from-paper
