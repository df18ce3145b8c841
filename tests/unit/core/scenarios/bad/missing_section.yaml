# expect-key: controller
# expect-line: 1
# expect-text: missing required section
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
