# expect-key: include
# expect-line: 4
# expect-text: not found
include: no_such_file.yaml
