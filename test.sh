#!/usr/bin/env bash
# The whole test suite: set up .venv with the dev tools and ROS 2 (wheels, the repo's message
# packages built in), then pytest, ruff and mypy. ROS traffic stays on loopback.
set -euo pipefail
cd "$(dirname "$0")"
scripts/venv.sh dev
scripts/ros.sh
scripts/browser.sh
export FASTDDS_DEFAULT_PROFILES_FILE="$PWD/rollover_ros/config/fastdds_loopback.xml"
status=0
.venv/bin/python -m pytest "$@" || status=$?
if [ "$status" -eq 5 ]; then
  echo "error: pytest collected no tests" >&2
  exit 1
fi
[ "$status" -eq 0 ] || exit "$status"
.venv/bin/ruff check .
# from scratch, as on a clean clone: a warm incremental cache can pass what a fresh run does not
.venv/bin/mypy --no-incremental
echo "all checks passed"
