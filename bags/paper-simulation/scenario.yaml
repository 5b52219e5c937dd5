format: sma-scenario/1
name: paper-simulation
description: 'Paper Sect. 5 / Fig. 6: thermally constrained MPC in simulation'
model: paper-eq29
sample_time_s: 0.01
duration_s: 30.0
ambient_temperature_c: 22.0
mode: closed_loop
controller:
  horizon: 10
  output_weight: 1.0
  input_weight: 1.0e-09
  voltage_min_v: -8.0
  voltage_max_v: 8.0
  temperature_min_c: 50.0
  temperature_max_c: 55.0
  power_min_w: 0.0
  power_max_w: 1.0
  soft_state_limits: true
  offset_free: false
thermal:
  kind: linear-eq5
initial:
  deflection_m: 0.005
  velocity_m_s: 0.0
  temperature_c: 50.0
  power_w: 0.0
chirp: null
plant:
  kind: linear
  step_s: 0.001
  deflection_noise_m: 2.0e-06
  temperature_noise_c: 0.02
  power_noise_w: 0.002
  seed: 29
  amplifier_limit_v: null
  wire_guard: true
  mismatch:
    deformation_gain: 0.0
    natural_frequency: 0.0
    damping: 0.0
    positive_wire:
      resistance: 0.0
      heat_capacity: 0.0
      cooling: 0.0
    negative_wire:
      resistance: 0.0
      heat_capacity: 0.0
      cooling: 0.0
    ambient_k: 0.0
  disturbance:
    sensor_offset_m: 0.0
    force_static_m: 0.0
    force_start_s: 0.0
    impulse_m_s: 0.0
    impulse_time_s: 0.0
    extra_deflection_noise_m: 0.0
    extra_temperature_noise_c: 0.0
