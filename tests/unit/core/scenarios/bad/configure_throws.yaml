# expect-key: detector.params
# expect-line: 6
# expect-text: refused its configuration: threshold can not be used
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: configure_throws, params: {threshold: 2}}
controller: {plugin: fixture}
