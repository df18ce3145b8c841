# args: --set detector.params.threshold
# expect-key: detector.params.threshold
# expect-line: 0
# expect-text: expected KEY=VALUE
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
