# expect-key: detector.params.treshold
# expect-line: 9
# expect-text: allowed keys: threshold, min_area_px
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params:
    treshold: 10
controller: {plugin: fixture}
