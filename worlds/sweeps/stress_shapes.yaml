# Stress: S-shaped rows over a 12 m wavelength, 0.5 m amplitude (field 3's, 0.14 1/m at most)
# and 1.0 m (beyond: 0.27 1/m).
# Part of the stress suite (worlds/stress/README.md): the S-shaped 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/curved_field.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.field.s_amplitude_m: [0.5, 1.0]
x_label: "S amplitude (m), 12 m wavelength"
