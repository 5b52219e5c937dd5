# The beam not the model: its gain and natural frequency 20 % off, with a 100 um sensor offset,
# with and without the offset-free estimator. `sma study docs/studies/mismatch-beam.yaml`
format: sma-study/1
scenario: physical-simulation
set:
  plant.disturbance.sensor_offset_m: 1.0e-4
grid:
  plant.mismatch.deformation_gain: [-0.2, 0.0, 0.2]
  plant.mismatch.natural_frequency: [-0.2, 0.0, 0.2]
  controller.offset_free: [false, true]
plot: {x: plant.mismatch.deformation_gain, y: plant.mismatch.natural_frequency,
       panels: controller.offset_free, metric: iae_ratio}
