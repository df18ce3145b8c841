# Stress, closed canopy: the closed-canopy preset (growth stage 1.0, neighbouring rows' leaves
# overlapping) on the stress field. Swept over growth stage 1.0 and 1.3 by
# worlds/sweeps/stress_canopy.yaml.
include: [include/small_field.yaml, ../conditions/closed_canopy.yaml]
