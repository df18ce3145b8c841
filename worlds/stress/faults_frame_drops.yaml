# Each camera frame lost with probability 0.2 (grab hands out the previous one again).
world:
  faults:
    frame_drop_probability: 0.2
