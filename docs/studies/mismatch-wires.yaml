# One wire not the model: the positive wire's resistance and cooling 20 % off (the negative one as
# modelled), with a 100 um sensor offset, with and without the offset-free estimator.
# `sma study docs/studies/mismatch-wires.yaml`
format: sma-study/1
scenario: physical-simulation
set:
  plant.disturbance.sensor_offset_m: 1.0e-4
grid:
  plant.mismatch.positive_wire.resistance: [-0.2, 0.0, 0.2]
  plant.mismatch.positive_wire.cooling: [-0.2, 0.0, 0.2]
  controller.offset_free: [false, true]
plot: {x: plant.mismatch.positive_wire.resistance, y: plant.mismatch.positive_wire.cooling,
       panels: controller.offset_free, metric: band_violation_k_s}
