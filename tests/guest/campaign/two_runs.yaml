# Two runs over a grid, for the campaign through a separately started Dask scheduler.
name: two short runs over the spark offset
scenarios: [part_load_short.yaml]
grid:
  ecu.spark.offset_deg: [0.0, 2.0]
