#!/usr/bin/env bash
# The 24-run weed matrix (issue 12): weeds_uniform/weeds_patchy × Husky/bonnbot ×
# straight/S field × seeds 0, 1, 2, one run at a time under `nice -n 5`, then one markdown
# line per run (rows, mean ± std, missed/row, maneuvering space, stop; ✗ = off the target
# 4/4, ≤ 1 missed/row, ≤ 1.5 cm).
#
# Usage: worlds/stress/weed_matrix.sh [-b BINARY] [-o OUT_DIR] [-c CONDITION] [-t] [-- EXTRA_RUN_ARGS...]
#   -b BINARY   cropnav to run (default build/bin/cropnav)
#   -c CONDITION  run only weeds_uniform or weeds_patchy (two halves side by side; -t after both)
#   -o OUT_DIR  where the runs go, one directory per run (default /tmp/weed_matrix)
#   -t          table only: print the table from OUT_DIR's existing runs, run nothing
#   EXTRA_RUN_ARGS are passed to every run (e.g. --set navigation.row_min_area_m2=0.005)
# Run from the repository root. The S field is `--set world.field.shape=s_shape`.
set -euo pipefail
bin=build/bin/cropnav
out=/tmp/weed_matrix
table_only=0
only=
while [ $# -gt 0 ]; do
  case "$1" in
    -b) bin="$2"; shift 2 ;;
    -o) out="$2"; shift 2 ;;
    -t) table_only=1; shift ;;
    --) shift; break ;;
    -c) only="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "weed_matrix.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
extra=("$@")
conditions=(weeds_patchy weeds_uniform)
robots=(bonnbot husky)
fields=(s_shape straight)
seeds=(0 1 2)

if [ "$table_only" -eq 0 ]; then
  mkdir -p "$out"
  for c in "${conditions[@]}"; do
    [ -n "$only" ] && [ "$c" != "$only" ] && continue
    for r in "${robots[@]}"; do
      for f in "${fields[@]}"; do
        for s in "${seeds[@]}"; do
          dir="$out/${c}_${r}_${f}_s${s}"
          shape=()
          [ "$f" = s_shape ] && shape=(--set world.field.shape=s_shape)
          # A run that ends off the field or lost still writes metrics.json; its exit code is
          # not the matrix's business.
          nice -n 5 "$bin" run "worlds/stress/$c.yaml" --no-pictures --quiet --out "$dir" \
            --seed "$s" --set "robot.plugin=$r" "${shape[@]}" "${extra[@]}" \
            > "$dir.log" 2>&1 || true
        done
      done
    done
  done
fi

echo "| condition | robot | field | seed | rows | mean ± std (cm) | missed/row | maneuver (m) | stop |"
echo "|---|---|---|---|---|---|---|---|---|"
met=0
all_rows=0
total=0
for c in "${conditions[@]}"; do
  for r in "${robots[@]}"; do
    for f in "${fields[@]}"; do
      for s in "${seeds[@]}"; do
        m="$out/${c}_${r}_${f}_s${s}/metrics.json"
        total=$((total + 1))
        if [ ! -f "$m" ]; then
          echo "| $c | $r | $f | $s | (no metrics.json) | | | | |"
          continue
        fi
        line=$(python3 - "$m" "$c" "$r" "$f" "$s" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
c, r, f, s = sys.argv[2:6]
rv, rt = m["rows_visited"], m["rows_total"]
mean, std = m["mean_dist_cm"], m["std_dist_cm"]
missed = m["missed_crops_per_row"]
man = m.get("maneuver_space_m")
man_s = "–" if man is None else f"{man:.2f}"
ok = rv == rt and missed <= 1.0 and mean <= 1.5
print(f"{int(ok)} {int(rv == rt)} | {c} | {r} | {f} | {s} | {rv}/{rt} | {mean:.2f} ± {std:.2f} | "
      f"{missed:.2f} | {man_s} | {m['stop_code']} |" + ("" if ok else " ✗"))
EOF
)
        read -r ok rows rest <<< "$line"
        met=$((met + ok))
        all_rows=$((all_rows + rows))
        echo "$rest"
      done
    done
  done
done
echo
echo "$met of $total at target (4/4, ≤ 1 missed/row, ≤ 1.5 cm); $all_rows of $total visit every row"
