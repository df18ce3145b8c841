# expect-key: document
# expect-line: LINE
# expect-text: more than one YAML document
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture}
controller: {plugin: fixture}
---
world: {rows: 3}
