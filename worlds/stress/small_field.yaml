# Reference for the stress suite: the clean small field (4 rows of 8 m, straight).
include: [include/small_field.yaml]
