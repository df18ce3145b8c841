# Stress: frame latency 150 ms (the issue's limit) and 300 ms (beyond), 20 % dropped frames.
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/latency_drops.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.faults.frame_latency_s: [0.15, 0.3]
x_label: "frame latency (s), 20 % dropped"
