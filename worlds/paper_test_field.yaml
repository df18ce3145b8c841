# The default scenario: the paper's test field (8 rows of 20 m, 50 +- 5 cm), Husky, flat ground.
include: [include/pipeline.yaml, include/husky.yaml, include/paper_field.yaml]
