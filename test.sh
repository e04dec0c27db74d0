#!/usr/bin/env bash
# The whole test suite: set up .venv with the dev tools, then pytest, ruff and mypy.
set -euo pipefail
cd "$(dirname "$0")"
scripts/venv.sh dev
status=0
.venv/bin/python -m pytest "$@" || status=$?
if [ "$status" -eq 5 ]; then
  echo "error: pytest collected no tests" >&2
  exit 1
fi
[ "$status" -eq 0 ] || exit "$status"
.venv/bin/ruff check .
.venv/bin/mypy
echo "all checks passed"
