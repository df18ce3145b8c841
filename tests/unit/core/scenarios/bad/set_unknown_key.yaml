# args: --set detector.params.nope=1
# expect-key: detector.params.nope
# expect-line: 0
# expect-text: --set detector.params.nope=1
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
