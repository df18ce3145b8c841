#!/usr/bin/env bash
# Prints the stress suite's table (markdown, one line per run) from the sweeps' summary.csv:
#   worlds/stress/table.sh [SWEEPS_DIR]   (default out/sweeps; reads every stress*/summary.csv)
# Columns: sweep, the swept values, the field's row shape (from the run's config.yaml), seed, rows visited, rows driven again, mean ± std distance (cm), missed crops
# per row, maneuvering space (m), stop code, exit code.
set -euo pipefail
dir="${1:-out/sweeps}"
shopt -s nullglob
files=("$dir"/stress*/summary.csv)
if [ ${#files[@]} -eq 0 ]; then
  echo "table.sh: no $dir/stress*/summary.csv (run the stress sweeps first)" >&2
  exit 1
fi
echo "| sweep | setting | field | seed | rows | again | mean ± std (cm) | missed/row | maneuver (m) | stop | exit |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for f in "${files[@]}"; do
  sweep=$(basename "$(dirname "$f")")
  awk -F, -v sweep="$sweep" -v runs="$(dirname "$f")/runs" '
    NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
    {
      setting = ""
      for (i = 2; i < col["seed"]; ++i) {
        value = $i
        if (i == col["scenario"]) { sub(/.*\//, "", value); sub(/\.yaml$/, "", value) }
        setting = setting (setting == "" ? "" : " ") value
      }
      shape = "?"
      config = runs "/" $1 "/config.yaml"
      while ((getline line < config) > 0) {
        if (line ~ /^    shape: /) { shape = line; sub(/^    shape: /, "", shape); gsub(/"/, "", shape) }
      }
      close(config)
      # Rows driven twice (rows_driven_again; summary.csv files from before it have none: -).
      again = ("rows_driven_again" in col) ? $col["rows_driven_again"] : "-"
      printf "| %s | %s | %s | %s | %s/%s | %s | %.2f ± %.2f | %.2f | %.2f | %s | %s |\n", sweep, setting, shape,
             $col["seed"], $col["rows_visited"], $col["rows_total"], again, $col["mean_dist_cm"],
             $col["std_dist_cm"], $col["missed_crops_per_row"], $col["maneuver_space_m"],
             $col["stop_code"], $col["exit_code"]
    }' "$f"
done
