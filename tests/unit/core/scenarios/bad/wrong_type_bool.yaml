# expect-key: detector.params.normalise
# expect-line: 9
# expect-text: expected a bool
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params:
    normalise: maybe
controller: {plugin: fixture}
