# expect-key: detector.params.mode
# expect-line: 9
# expect-text: one of: fast, exact
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params:
    mode: slow
controller: {plugin: fixture}
