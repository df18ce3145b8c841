# The front camera fails at start and never delivers a frame.
world:
  faults:
    cameras: front
    camera_dead: true
