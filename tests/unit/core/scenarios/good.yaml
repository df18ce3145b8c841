# A valid scenario made only of the test fixture plugins (tests/plugins).
world:
  rows: 6
  terrain:
    amplitude_m: 0.02
backend:
  plugin: fixture
robot:
  plugin: fixture
  params:
    track_m: 0.8
detector:
  plugin: fixture
  params:
    threshold: 42
    mode: exact
    morph:
      kernel_px: 5
controller:
  plugin: fixture
  params: {gain: 2.5}
navigation:
  row_spacing_m: 0.45
run:
  seed: 7
