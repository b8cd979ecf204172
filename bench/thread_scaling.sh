#!/bin/bash
set -euo pipefail
exe="${1:-build/penumbra}"
# Thread scaling and 30 Hz check (issue 8): each algorithm at 1 and 2 threads, alternating, two
# rounds, median of 20 frames (10 at 1920x1080). Run from the repository root after a build:
#   bench/thread_scaling.sh [build/penumbra]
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
uptime
