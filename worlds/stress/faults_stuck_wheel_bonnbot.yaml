# The self-built robot's left wheel seized from 4 s (it has one wheel per side).
include: [../include/bonnbot.yaml]
world:
  faults:
    stuck_wheel: left
    stuck_wheel_from_s: 4.0
