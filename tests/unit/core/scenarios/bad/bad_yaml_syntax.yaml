# expect-key: YAML syntax error
# expect-line: 8
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params: {threshold: 3
controller: {plugin: fixture}
