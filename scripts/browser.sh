#!/usr/bin/env bash
# Debian's Chromium for the headless-browser test of the batch reports: installed with apt-get
# when missing and this runs as root (as CI does); otherwise says how to install it, and the
# test is skipped (outside CI) with the same advice.
set -euo pipefail
if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then
  exit 0
fi
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing Debian's chromium for the report test (apt-get)" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
else
  echo "note: no chromium; the headless-browser test of the reports will be skipped." \
       "Install it with: sudo apt-get install chromium" >&2
fi
