# expect-key: detector.plugin
# expect-line: 7
# expect-text: missing
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  params: {threshold: 3}
controller: {plugin: fixture}
