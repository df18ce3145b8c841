# expect-key: detector.params.threshold
# expect-line: 8
# expect-text: expected a double
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params: {threshold: abc}
controller: {plugin: fixture}
