# Both cameras deliver black frames (with stamps) for 1 s from 6 s.
world:
  faults:
    blackout_from_s: 6.0
    blackout_duration_s: 1.0
    blackout: black
