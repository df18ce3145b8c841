# Velocity commands reach the wheels 100 ms after they were sent.
world:
  faults:
    command_latency_s: 0.1
