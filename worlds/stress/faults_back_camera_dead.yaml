# The back camera fails at start: the row end needs it.
world:
  faults:
    cameras: back
    camera_dead: true
