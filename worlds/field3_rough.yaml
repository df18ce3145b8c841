# field3 on rough terrain (terrain noise and raised beds).
include: [field3.yaml, include/rough.yaml]
