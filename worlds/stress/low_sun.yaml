# Stress, low sun with shadows: the low-sun preset (12 deg elevation across the rows, long cast
# shadows, warm light) on the stress field. Swept over 12 and 6 deg by
# worlds/sweeps/stress_low_sun.yaml.
include: [include/small_field.yaml, ../conditions/low_sun.yaml]
