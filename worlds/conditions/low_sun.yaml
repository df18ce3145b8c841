# Low sun: morning/evening light, the sun 12 deg above the horizon from the side of the rows
# (azimuth 80 deg: across them), so plants and the robot cast shadows several times their height
# long; warm light (3300 K), less sky light. Follows the "shadows / direct sunlight"
# variation of de Silva et al., "Vision based crop row navigation under varying field
# conditions in arable fields", reported there among the hardest for colour-based detection.
world:
  light:
    sky: sun
    shadows: true
    sun_elevation_deg: 12
    sun_azimuth_deg: 80
    ambient: 0.2
    intensity: 0.9
    color_temperature_k: 3300
