# expect-key: world.rowz
# expect-line: 5
# expect-text: allowed keys: rows, row_length_m, shape, terrain
world:
  rowz: 3
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
