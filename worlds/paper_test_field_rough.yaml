# The paper's test field on rough terrain.
include: [paper_test_field.yaml, include/rough.yaml]
