#!/usr/bin/env bash
# The main job on the bundled data: set up .venv, install, reproduce Table 3 of the paper
# from its own numbers and by fitting the (synthetic) test records in bags/, with figures.
set -euo pipefail
cd "$(dirname "$0")"
scripts/venv.sh
.venv/bin/rollover table3 --from-paper
echo
.venv/bin/rollover table3 --bags bags --figures out/figures
