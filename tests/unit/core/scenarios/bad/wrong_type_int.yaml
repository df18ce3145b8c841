# expect-key: detector.params.min_area_px
# expect-line: 9
# expect-text: expected an int
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params:
    min_area_px: 2.5
controller: {plugin: fixture}
