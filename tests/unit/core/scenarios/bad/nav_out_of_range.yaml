# expect-key: navigation.row_spacing_m
# expect-line: 9
# expect-text: range [0.1, 3.0]
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
navigation:
  row_spacing_m: 10
