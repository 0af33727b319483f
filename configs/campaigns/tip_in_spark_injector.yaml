# The default closed-loop scenario (the tip-in to full load at 2500 rpm)
# over three offsets of the ECU's spark map and two tolerances of cylinder
# 1's injector: 6 lock-step runs. `ecu-stub campaign` (tools/campaign.sh on a
# host without SocketCAN) writes campaign.csv, junit.xml and campaign.png.
name: tip-in over spark offsets and injector tolerances
scenarios: [../scenarios/tip_in_2500rpm.yaml]
grid:
  ecu.spark.offset_deg: [-4.0, 0.0, 4.0]                # deg, added to the whole spark map
  sim.inputs.cyl1.injector_flow_fraction: [0.95, 1.05]  # cylinder 1 delivers 5 % less / more than commanded
figure: full-load torque   # campaign.png: this assertion's deciding value (the highest torque) per key
