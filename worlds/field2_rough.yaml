# field2 on rough terrain (terrain noise and raised beds).
include: [field2.yaml, include/rough.yaml]
