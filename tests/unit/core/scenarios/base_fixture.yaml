# Shared part for include tests.
backend: {plugin: fixture}
robot: {plugin: fixture}
detector: {plugin: fixture, params: {threshold: 20}}
controller: {plugin: fixture}
