# Four runs, the last made to fail: an ECU that aims at lambda 1.15 leaves
# the scenario's band.
name: four short runs, one failing
scenarios: [part_load_short.yaml]
runs:
  - {}
  - {ecu.spark.offset_deg: 3.0}
  - {sim.inputs.cyl1.injector_flow_fraction: 1.05}
  - {ecu.lambda.target: 1.15}
figure: lambda in band
