#!/usr/bin/env bash
# scripts/timed.sh [--quiet] NAME COMMAND...: runs COMMAND, with one line when it starts and one when
# it ends (its time, or its exit status), so that a long quiet step (apt, pip -q, the C++ build) is
# seen working. --quiet: COMMAND's standard output is dropped (its errors are kept).
set -uo pipefail
quiet=0
if [ "${1:-}" = "--quiet" ]; then quiet=1; shift; fi
name=$1
shift
t0=$(date +%s)
echo "[$(date +%H:%M:%S)] $name ..."
if [ $quiet -eq 1 ]; then "$@" >/dev/null; else "$@"; fi
rc=$?
dt=$(($(date +%s) - t0))
if [ $rc -eq 0 ]; then
  echo "[$(date +%H:%M:%S)] $name: done in $((dt / 60)) min $((dt % 60)) s"
else
  echo "[$(date +%H:%M:%S)] $name: FAILED (exit $rc) after $((dt / 60)) min $((dt % 60)) s" >&2
fi
exit $rc
