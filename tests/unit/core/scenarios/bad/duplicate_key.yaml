# expect-key: detector
# expect-line: 7
# expect-text: duplicate key
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
