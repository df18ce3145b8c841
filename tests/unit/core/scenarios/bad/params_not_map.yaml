# expect-key: controller.params
# expect-line: 9
# expect-text: expected a map of parameters, found a list
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller:
  plugin: fixture
  params: [1, 2]
