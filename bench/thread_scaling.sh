#!/bin/bash
set -euo pipefail
# Thread scaling and 30 Hz check (issue 8 target 3). Run from the repository root after a build:
#   bench/thread_scaling.sh [build/penumbra] [interleaved|separate] [frames]
# interleaved (the default): `penumbra bench --scaling`, 1 and 2 threads in ONE process with the
# frames interleaved A B B A ..., so a neighbour's load on a shared machine hits both sides
# alike; every algorithm at 640x480, then the hard-shadow ones at 1920x1080, each table with
# the cores the 2-thread side got (bench/RESULTS.md, "In-process interleaved thread scaling").
# It exits non-zero if a 1-thread and a 2-thread frame differ in a byte.
# separate: the older comparison of separate processes (1 then 2 threads, two rounds, median
# of 20 frames, 10 at 1920x1080), kept to compare with the earlier RESULTS.md tables.
exe="${1:-build/penumbra}"
mode="${2:-interleaved}"
frames="${3:-30}"
case "$mode" in
interleaved)
  echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
  "$exe" bench --scaling --frames "$frames"
  echo
  echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
  "$exe" bench --scaling --frames "$frames" --res 1920x1080 \
    --scaling-algo shadowmap --scaling-algo pcf --scaling-algo sv-zpass --scaling-algo sv-zfail
  ;;
separate)
  for round in 1 2; do
  for a in none shadowmap pcf pcss sv-zpass sv-zfail accum wedges; do
    for t in 1 2; do
      "$exe" bench --algo $a --threads $t --frames 20 | python3 -c "import json,sys; d=json.loads(sys.stdin.read().strip().splitlines()[-1]); print('$round', d['algo'], d['res'], d['threads'], round(d['median_ms'],2))"
    done
  done
  for a in shadowmap pcf sv-zpass sv-zfail; do
    for t in 1 2; do
      "$exe" bench --algo $a --threads $t --frames 10 --res 1920x1080 | python3 -c "import json,sys; d=json.loads(sys.stdin.read().strip().splitlines()[-1]); print('$round', d['algo'], d['res'], d['threads'], round(d['median_ms'],2))"
    done
  done
  done
  ;;
*)
  echo "thread_scaling.sh: unknown mode '$mode' (interleaved or separate)" >&2
  exit 2
  ;;
esac
uptime
