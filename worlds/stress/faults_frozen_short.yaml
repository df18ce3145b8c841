# A camera driver that sticks for 1 s at 6 s and recovers.
world:
  faults:
    freeze_from_s: 6.0
    freeze_duration_s: 1.0
