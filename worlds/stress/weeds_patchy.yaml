# Stress, weeds (patchy): 40 weeds per m^2 on average, all in patches (a Thomas cluster
# process: 0.5 patches per m^2 of 80 weeds each, 0.3 m spread), so some windows are full of
# weeds and others clean; shapes and sizes as in weedy.yaml. Swept over 40 and 80 per m^2
# (patch_weeds_mean 80, 160) by worlds/sweeps/stress_weeds_patchy.yaml.
include: [include/small_field.yaml]
world:
  weeds:
    density_per_m2: 0
    patch_density_per_m2: 0.5
    patch_radius_m: 0.3
    patch_weeds_mean: 80
    radius_min_m: 0.015
    radius_max_m: 0.06
    share_rosette: 1
    share_grass: 2
    share_broadleaf: 2
    share_clover: 1
