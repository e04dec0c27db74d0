#!/usr/bin/env bash
# Create .venv (if missing) and install the project into it, editable.
# Usage: scripts/venv.sh [EXTRAS]     e.g. scripts/venv.sh dev
# Idempotent: skips pip when pyproject.toml and the extras are unchanged since the last install.
# PYTHON picks the interpreter (default python3.11, else python3; must be >= 3.11).
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${1:-}"
py="${PYTHON:-}"
if [ -z "$py" ]; then
  if command -v python3.11 >/dev/null 2>&1; then py=python3.11; else py=python3; fi
fi
if ! "$py" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
  echo "error: need Python >= 3.11 (tried '$py'); set PYTHON=/path/to/python3.11" >&2
  exit 1
fi
if [ ! -x .venv/bin/python ]; then
  if ! "$py" -m venv .venv; then
    rm -rf .venv
    echo "error: '$py -m venv' failed. On Debian/Ubuntu: sudo apt-get install python3-venv" >&2
    exit 1
  fi
fi
# One stamp per install: .venv/.installed-<hash of pyproject.toml>-<extras>. An install with
# the dev extras also serves a plain one, so ./run.sh after ./test.sh installs nothing.
hash=$(sha256sum pyproject.toml | cut -c1-16)
stamp=".venv/.installed-$hash-${extras:-base}"
if [ -f "$stamp" ] || { [ -z "$extras" ] && compgen -G ".venv/.installed-$hash-*" >/dev/null; }; then
  exit 0
fi
.venv/bin/python -m pip install --quiet --upgrade pip
spec="."
[ -n "$extras" ] && spec=".[$extras]"
.venv/bin/python -m pip install --quiet -e "$spec"
rm -f .venv/.installed-*
touch "$stamp"
