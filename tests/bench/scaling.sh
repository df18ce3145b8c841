#!/bin/bash
# Cost and memory of `cropnav run` against the field size: 4, 32 and 200 rows of the default
# field, render-free (truth detector) and rendered (exg, both cameras at a small resolution),
# each run SIM_S simulated seconds. Prints per run: ticks, the loop's wall time and real-time
# factor (metrics.json; includes start()), the process's CPU (user + sys) and its peak RSS
# (/usr/bin/time -v). CPU per tick is the difference of a SIM_S and a 2*SIM_S run over the
# extra ticks, so field generation and start-up drop out; render-free runs are 4x longer (their
# ticks are 15x cheaper, and the CPU times have 10 ms steps). MODES picks the modes.
#   [MODES="render-free rendered"] tests/bench/scaling.sh [CROPNAV_BIN] [SIM_S] [WIDTHxHEIGHT]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
bin=${1:-$here/build/bin/cropnav}
sim_s=${2:-10}
size=${3:-160x120}
w=${size%x*}
h=${size#*x}
out=$(mktemp -d /tmp/cropnav-scaling.XXXXXX)
trap 'rm -rf "$out"' EXIT

# run MODE ROWS SECONDS -> "ticks loop_wall_s rtf cpu_s rss_mb"
run() {
  local mode=$1 rows=$2 secs=$3 dir="$out/$1-$2-$3"
  local extra=(--set detector.plugin=truth --set backend.params.render=false)
  if [ "$mode" = rendered ]; then
    extra=()
    for cam in front_camera back_camera; do
      extra+=(--set robot.params.$cam.width_px=$w --set robot.params.$cam.height_px=$h)
    done
  fi
  # Not completing the field (the time limit) is the expected stop here.
  /usr/bin/time -v -o "$dir.time" nice -n 10 "$bin" run "$here/worlds/paper_test_field.yaml" \
    --quiet --no-pictures --out "$dir" --set world.field.rows="$rows" \
    --set run.max_sim_time_s="$secs" "${extra[@]}" >/dev/null 2>"$dir.err" || true
  [ -f "$dir/metrics.json" ] || { echo "run failed: $(cat "$dir.err")" >&2; exit 1; }
  python3 - "$dir" <<'PY'
import json, re, sys
d = sys.argv[1]
m = json.load(open(d + "/metrics.json"))
t = open(d + ".time").read()
cpu = sum(float(re.search(p + r": ([0-9.]+)", t).group(1))
          for p in ("User time \(seconds\)", "System time \(seconds\)"))
rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1)) / 1024
ticks = len(open(d + "/trajectory.csv").read().splitlines()) - 1
print(ticks, m["wall_time_s"], m["real_time_factor"], cpu, rss)
PY
}

printf "%-9s %5s %6s %9s %8s %8s %12s\n" mode rows ticks loop_rtf cpu_s rss_mb cpu_ms/tick
for mode in ${MODES:-render-free rendered}; do
  secs=$sim_s
  [ "$mode" = render-free ] && secs=$((4 * sim_s))
  for rows in 4 32 200; do
    read -r t1 _ _ c1 _ < <(run "$mode" "$rows" "$secs")
    read -r t2 _ rtf2 c2 rss2 < <(run "$mode" "$rows" $((2 * secs)))
    python3 -c "print('%-9s %5d %6d %9.1f %8.2f %8.0f %12.3f' % ('$mode'[:9], $rows, $t2, $rtf2, $c2, $rss2, 1e3 * ($c2 - $c1) / max(1, $t2 - $t1)))"
  done
done
