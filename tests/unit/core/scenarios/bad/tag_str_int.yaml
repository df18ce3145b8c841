# expect-key: world.rows
# expect-line: 9
# expect-text: YAML tags are not supported
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
world:
  rows: !!str 7
