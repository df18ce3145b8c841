# Stress, weeds (uniform): 40 weeds per m^2 scattered uniformly over the field, the issue's
# upper limit, of the four weed shapes in weedy.yaml's shares and sizes (1.5-6 cm radius).
# Swept over 40 and 80 per m^2 by worlds/sweeps/stress_weeds.yaml.
include: [include/small_field.yaml]
world:
  weeds:
    density_per_m2: 40
    radius_min_m: 0.015
    radius_max_m: 0.06
    share_rosette: 1
    share_grass: 2
    share_broadleaf: 2
    share_clover: 1
