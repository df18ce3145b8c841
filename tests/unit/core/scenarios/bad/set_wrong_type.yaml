# args: --set run.control_rate_hz=fast
# expect-key: run.control_rate_hz
# expect-line: 0
# expect-text: expected a double
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
