# Stress, image noise and exposure flicker: per-pixel noise sigma 15 (8-bit levels) and a
# per-frame exposure gain exp(0.26 N(0,1)), i.e. +-30 % at one standard deviation
# (exp(0.26) = 1.30). Swept over sigma 15 and 30 by worlds/sweeps/stress_noise.yaml.
include: [include/small_field.yaml]
backend:
  params:
    image_noise_std: 15
    exposure_std: 0.26
