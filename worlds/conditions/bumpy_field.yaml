# Bumpy field: uneven, cloddy ground after tillage: terrain bumps up to 8 cm over ~1.2 m,
# 3 cm raised beds under the rows, clod texture, stones and straw residue from the previous
# crop. Follows the uneven-terrain field variation of de Silva et al., "Vision based crop row
# navigation under varying field conditions in arable fields" (camera pitch and roll on rough
# ground) and the stones/residue of Romea's cropcraft fields.
world:
  terrain:
    amplitude_m: 0.08
    correlation_length_m: 1.2
    octaves: 4
    ridge_height_m: 0.03
  soil:
    texture: 0.5
    stone_density_per_m2: 4
    stone_size_min_m: 0.01
    stone_size_max_m: 0.06
    straw_density_per_m2: 15
    straw_length_m: 0.1
