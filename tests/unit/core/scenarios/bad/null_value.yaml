# expect-key: detector.params.threshold
# expect-line: 9
# expect-text: found nothing (null)
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params:
    threshold:
controller: {plugin: fixture}
