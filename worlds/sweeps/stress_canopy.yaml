# Stress: closed canopy, growth stage 1.0 (row closure) and 1.3 (beyond: leaves reach 0.78 row
# spacings).
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/closed_canopy.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.crop.growth_stage: [1.0, 1.3]
x_label: "growth stage"
