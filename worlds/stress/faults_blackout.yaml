# Both cameras deliver nothing for 1 s from 6 s (mid-row on the tiny field), then recover.
world:
  faults:
    blackout_from_s: 6.0
    blackout_duration_s: 1.0
    blackout: none
