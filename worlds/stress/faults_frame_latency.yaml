# Camera frames delivered 150 ms after their exposure (stamped at the exposure).
world:
  faults:
    frame_latency_s: 0.15
