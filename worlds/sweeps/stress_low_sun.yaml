# Stress: low sun with shadows across the rows, 12 deg (low_sun.yaml) and 6 deg (beyond).
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/low_sun.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.light.sun_elevation_deg: [12, 6]
x_label: "sun elevation (deg)"
