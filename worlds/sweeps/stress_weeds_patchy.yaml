# Stress: patchy weeds, 0.5 patches per m^2 of 80 (40 per m^2, the issue's limit) or 160 weeds
# (80 per m^2, beyond).
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/weeds_patchy.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.weeds.patch_weeds_mean: [80, 160]
x_label: "weeds per patch (0.5 patches per m^2)"
