# field4 on rough terrain (terrain noise and raised beds).
include: [field4.yaml, include/rough.yaml]
