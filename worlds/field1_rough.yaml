# field1 on rough terrain (terrain noise and raised beds).
include: [field1.yaml, include/rough.yaml]
