# Both at once, the stress suite's limit: 150 ms latency and 20 % dropped frames.
world:
  faults:
    frame_latency_s: 0.15
    frame_drop_probability: 0.2
