# The paper's test field driven by the self-built robot.
include: [include/pipeline.yaml, include/bonnbot.yaml, include/paper_field.yaml]
