# Closed canopy: sugar beet at row closure (growth stage 1.0: mean leaf reach 0.6 row spacings,
# leaves of neighbouring rows overlap, the soil almost hidden), some lower leaves yellowing.
# Follows the "late growth stage / large plants" variation of de Silva et al., "Vision based
# crop row navigation under varying field conditions in arable fields", where the inter-row
# gap a colour detector relies on disappears.
world:
  crop:
    species: beet
    growth_stage: 1.0
    size_variation: 0.2
  plants:
    tilt_std_deg: 8
    yellowing: 0.15
