# Stress: motion blur and JPEG 40 at 1 m/s, 15 ms shutter (in the issue's range) and 40 ms
# (beyond: 4 cm of motion per frame).
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/blur_jpeg.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  backend.params.camera.exposure_time_s: [0.015, 0.04]
x_label: "exposure time (s) at 1 m/s, JPEG 40"
