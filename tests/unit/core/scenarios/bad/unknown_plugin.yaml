# expect-key: detector.plugin
# expect-line: 6
# expect-text: unknown detector plugin 'fixtur'
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixtur}
controller: {plugin: fixture}
