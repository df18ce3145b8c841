# The front left wheel's motor holds zero speed from 4 s (a seized motor or brake).
world:
  faults:
    stuck_wheel: left
    stuck_wheel_from_s: 4.0
