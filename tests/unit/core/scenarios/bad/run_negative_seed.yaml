# expect-key: run.seed
# expect-line: 9
# expect-text: out of range
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
run:
  seed: -1
