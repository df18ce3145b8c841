# Maize, mid season: maize at 75 cm rows with 15-20 cm in-row spacing, half grown (growth stage
# 0.5: strap leaves about 25 cm long, plants about 0.5 m tall), leaning a little. Follows the
# maize fields of CRBD (Vidovic et al., Pattern Recognition 55, 2016), most of its photos.
world:
  field:
    row_spacing_m: 0.75
    row_spacing_std_m: 0.04
  crop:
    species: maize
    growth_stage: 0.5
    size_variation: 0.25
  plants:
    gap_min_m: 0.15
    gap_max_m: 0.2
    tilt_std_deg: 6
navigation:
  row_spacing_m: 0.75
