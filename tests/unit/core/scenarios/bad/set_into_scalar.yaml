# args: --set detector.plugin.x=1
# expect-key: detector.plugin.x
# expect-line: 0
# expect-text: can not set a key inside a scalar
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
