# Stress, missing plants: 40 % of the plant positions empty (single plants, the issue's upper
# limit). Swept over 40 and 60 % by worlds/sweeps/stress_missing.yaml.
include: [include/small_field.yaml]
world:
  plants:
    missing_probability: 0.4
