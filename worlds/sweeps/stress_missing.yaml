# Stress: missing plants, 40 % (the issue's limit) and 60 % (beyond).
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/missing_plants.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.plants.missing_probability: [0.4, 0.6]
x_label: "share of missing plants"
