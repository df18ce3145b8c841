scenario: tiny.yaml
seeds: [0, 1, {from: 5, to: 7}]
set: {world.field.rows: 2}
grid:
  scenario: [tiny.yaml, paper_test_field.yaml]
  robot.params.front_camera.tilt_deg: {from: 60, to: 70, step: 5}
  controller.params.gain: [0.5, 1.0]
x_label: "tilt"
