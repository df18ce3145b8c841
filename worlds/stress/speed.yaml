# Stress, speed: driving at 1.0 m/s, the top of the issue's range (0.25-1.0 m/s) and the
# robots' speed limit. Swept over 0.25 and 1.0 m/s by worlds/sweeps/stress_speed.yaml, and
# beyond it (1.25 m/s, the robots' limits raised) by stress_speed_beyond.yaml.
include: [include/small_field.yaml]
navigation:
  forward_speed_mps: 1.0
