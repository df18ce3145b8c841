# Stress: arc-shaped rows, 10 m radius (in range) and 5 m (beyond).
# Part of the stress suite (worlds/stress/README.md): the 4-row stress field with arc-shaped rows, both
# robots, the issue's limit and beyond it.
scenario: ../stress/arc.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.field.arc_radius_m: [10, 5]
x_label: "arc radius (m)"
