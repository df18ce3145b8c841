# Early season: sugar-beet seedlings of a few leaves (growth stage 0.15, leaf reach about 4 cm),
# bare soil between the rows, a few small weeds. Follows the "early growth stage / small
# plants" field variation of de Silva et al., "Vision based crop row navigation under varying
# field conditions in arable fields" (Husky), where little green marks the rows.
world:
  crop:
    species: beet
    growth_stage: 0.15
    size_variation: 0.35
  plants:
    tilt_std_deg: 4
  weeds:
    density_per_m2: 3
    radius_min_m: 0.005
    radius_max_m: 0.015
    share_rosette: 1
    share_grass: 1
