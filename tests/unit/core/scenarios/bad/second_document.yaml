# expect-key: YAML document
# expect-line: 9
# expect-text: more than one YAML document
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
---
world: {rows: 3}
