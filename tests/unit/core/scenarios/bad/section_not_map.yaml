# expect-key: robot
# expect-line: 5
# expect-text: expected a map {plugin: NAME
backend: {plugin: fixture}
robot: fixture
detector: {plugin: fixture}
controller: {plugin: fixture}
