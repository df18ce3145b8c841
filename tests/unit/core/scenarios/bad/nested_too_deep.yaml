# expect-key: world.rows
# expect-line: 9
# expect-text: nested deeper than 64 levels
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
world:
  rows: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]
