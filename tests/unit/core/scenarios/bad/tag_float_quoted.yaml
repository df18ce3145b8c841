# expect-key: world.row_length_m
# expect-line: 9
# expect-text: YAML tags are not supported
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
world:
  row_length_m: !!float "5"
