# expect-key: controller.params.gain
# expect-line: 9
# expect-text: expected a double
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller:
  plugin: fixture
  params: {gain: "2.5"}
