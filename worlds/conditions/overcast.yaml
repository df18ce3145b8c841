# Overcast: diffuse light only (no direct sun, no cast shadows), dimmer (0.6) and slightly
# bluish (7000 K), the soil moister and darker in patches. Follows the "cloudy / diffuse
# light" condition of de Silva et al., "Vision based crop row navigation under varying field
# conditions in arable fields" (field runs under varying daylight).
world:
  light:
    sky: overcast
    intensity: 0.6
    color_temperature_k: 7000
  soil:
    wet_fraction: 0.3
    wet_patch_size_m: 2.0
