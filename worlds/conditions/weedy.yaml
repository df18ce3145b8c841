# Weedy: dense, patchy weeds (a Thomas cluster process: a patch every ~4 m^2 with ~40 weeds of
# 30 cm spread, plus uniform scatter and weeds inside the crop row) of four shapes, grass and
# broadleaf weeds dominating. Follows the "high weed density" variation of de Silva et al.,
# "Vision based crop row navigation under varying field conditions in arable fields", reported
# there among the hardest for colour-based row detection.
world:
  weeds:
    density_per_m2: 15
    radius_min_m: 0.015
    radius_max_m: 0.06
    in_row_density_per_m2: 20
    in_row_band_m: 0.06
    patch_density_per_m2: 0.25
    patch_radius_m: 0.3
    patch_weeds_mean: 40
    share_rosette: 1
    share_grass: 2
    share_broadleaf: 2
    share_clover: 1
