# Stress: runs of missing plants 0.3-1.0 m (the issue's limit) and 0.3-2.0 m (beyond), starting
# at 5 % of the positions, 10 % single plants missing.
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/gap_runs.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.plants.gap_run_max_m: [1.0, 2.0]
x_label: "longest gap (m)"
