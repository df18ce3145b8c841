# expect-key: detector.params.threshold
# expect-line: 9
# expect-text: out of range
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params:
    threshold: 300
controller: {plugin: fixture}
