# Terrain noise: +-3 cm bumps with 1.5 m correlation length and raised beds under the rows.
world:
  terrain:
    amplitude_m: 0.03
    correlation_length_m: 1.5
    octaves: 4
    ridge_height_m: 0.02
