# Robustness to a wrong camera tilt (paper Fig. 7 top): the real cameras are tilted 50-90 deg,
# the controller and the navigation keep assuming 75 deg. Paper: 100 % rows for 62-80 deg.
# A shortened paper field (4 rows of 8 m) keeps the sweep to minutes on two cores.
scenario: ../paper_test_field.yaml
seeds: [0]
run_time_limit_s: 900
set:
  world.field.rows: 4
  world.field.row_length_m: 8
  controller.params.tilt_deg: 75
  navigation.camera_tilt_deg: 75
grid:
  # The back camera mirrors the front camera's tilt (robots/README.md).
  robot.params.front_camera.tilt_deg: {from: 50, to: 90, step: 2.5}
x_label: "actual camera tilt (deg); assumed 75"
paper:
  source: "Ahmadi et al., ICRA 2020, Fig. 7 (top)"
  claim: "100 % rows visited for an actual camera tilt of 62°–80° with 75° assumed."
  range: [62, 80]
  metric: visited_pct
  value: 100
