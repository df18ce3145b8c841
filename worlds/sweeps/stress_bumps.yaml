# Stress: terrain bumps up to 8 cm (the issue's limit) and 12 cm (beyond), bumpy_field.yaml's
# beds, clods, stones and straw.
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/bumps.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.terrain.amplitude_m: [0.08, 0.12]
x_label: "terrain amplitude (m)"
