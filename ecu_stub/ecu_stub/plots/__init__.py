"""PNG plots: a run's outputs and step timing (series), an engine run (engine), a scenario
run (scenario)."""
