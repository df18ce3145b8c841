# Stress, motion blur and JPEG at 1 m/s: 15 ms shutter (3 sub-frames: the robot moves 1.5 cm
# during the exposure) and JPEG quality 40 on every frame, driving at the Husky's top speed.
# Swept over 15 and 40 ms exposure by worlds/sweeps/stress_blur.yaml.
include: [include/small_field.yaml]
backend:
  params:
    camera:
      exposure_time_s: 0.015
      blur_samples: 3
      jpeg_quality: 40
navigation:
  forward_speed_mps: 1.0
