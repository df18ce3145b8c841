# expect-key: detector.params.morph.kernel
# expect-line: 10
# expect-text: allowed keys: kernel_px
backend: {plugin: fixture}
robot: {plugin: fixture}
detector:
  plugin: fixture
  params:
    morph:
      kernel: 3
controller: {plugin: fixture}
