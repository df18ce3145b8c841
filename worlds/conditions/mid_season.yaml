# Mid season: sugar beet half grown (growth stage 0.5, leaf reach about 13 cm on 50 cm rows),
# plants of the same row touching, the inter-row still open, some scattered weeds. Follows the
# "medium growth stage" field variation of de Silva et al., "Vision based crop row navigation
# under varying field conditions in arable fields".
world:
  crop:
    species: beet
    growth_stage: 0.5
    size_variation: 0.3
  plants:
    tilt_std_deg: 6
    yellowing: 0.05
  weeds:
    density_per_m2: 2
    radius_min_m: 0.01
    radius_max_m: 0.04
    share_rosette: 1
    share_broadleaf: 1
