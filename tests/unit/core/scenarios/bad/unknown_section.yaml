# expect-key: detectr
# expect-line: 7
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
detectr: {plugin: fixture}
