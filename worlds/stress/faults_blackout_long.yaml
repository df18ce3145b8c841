# Both cameras deliver nothing for 5 s from 6 s: longer than run.camera_lost_s.
world:
  faults:
    blackout_from_s: 6.0
    blackout_duration_s: 5.0
    blackout: none
