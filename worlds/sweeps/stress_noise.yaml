# Stress: image noise sigma 15 (the issue's limit) and 30 (beyond), with +-30 % exposure flicker.
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/noise_flicker.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  backend.params.image_noise_std: [15, 30]
x_label: "image noise sigma (8-bit levels), exposure_std 0.26"
