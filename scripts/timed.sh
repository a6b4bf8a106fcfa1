#!/usr/bin/env bash
# scripts/timed.sh NAME COMMAND...: runs COMMAND, with one line when it starts and one when it ends
# (its time, or its exit status), so that a long quiet step (apt, pip -q, the C++ build) is seen working.
set -uo pipefail
name=$1
shift
t0=$(date +%s)
echo "[$(date +%H:%M:%S)] $name ..."
"$@"
rc=$?
dt=$(($(date +%s) - t0))
if [ $rc -eq 0 ]; then
  echo "[$(date +%H:%M:%S)] $name: done in $((dt / 60)) min $((dt % 60)) s"
else
  echo "[$(date +%H:%M:%S)] $name: FAILED (exit $rc) after $((dt / 60)) min $((dt % 60)) s" >&2
fi
exit $rc
