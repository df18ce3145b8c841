# expect-key: world.rows
# expect-line: 9
# expect-text: range [1, 
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
world:
  rows: 0
