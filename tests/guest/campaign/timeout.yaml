# One run that cannot finish within its timeout_s: the simulator is killed
# and the run recorded as an ERROR.
name: a run past its timeout
scenarios: [part_load_short.yaml]
runs:
  - {}
timeout_s: 5
