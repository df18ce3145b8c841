# Stress, terrain bumps: the bumpy-field preset (bumps up to 8 cm over 1.2 m, 3 cm raised beds,
# clods, stones, straw) on the stress field. Swept over 8 and 12 cm by
# worlds/sweeps/stress_bumps.yaml.
include: [include/small_field.yaml, ../conditions/bumpy_field.yaml]
