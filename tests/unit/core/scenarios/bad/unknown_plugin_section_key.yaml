# expect-key: detector.parms
# expect-line: 8
# expect-text: allowed keys: plugin, params, library
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  parms: {threshold: 3}
controller: {plugin: fixture}
