# Sect. 4.1: open-loop chirp, 8 V peak, 1 Hz to 15 Hz over 300 s at Ts = 1 ms, recorded so that
# `sma identify` can fit the deformation and thermal models to it. On Joule-heated wires
# (plant.kind physical) 8 V would hold them some 500 K above ambient: there the amplitude is
# scheduled by the wires' model to keep the hotter below wire_limit_c (sma_beam_model.excitation).
format: sma-scenario/1
name: chirp-identification
description: "Paper Sect. 4.1: open-loop chirp for system identification"
model: paper-eq29
sample_time_s: 0.001
duration_s: 300.0
ambient_temperature_c: 22.0
mode: chirp
chirp:
  amplitude_v: 8.0
  start_hz: 1.0
  end_hz: 15.0
  wire_limit_c: 55.0        # Joule-heated wires only; below the wire guard's 60 degC cutoff
initial:
  deflection_m: 0.0
  velocity_m_s: 0.0
  temperature_c: null       # ambient
  power_w: 0.0
plant:
  kind: linear
  step_s: 0.001
  deflection_noise_m: 2.0e-6
  temperature_noise_c: 0.02
  power_noise_w: 0.002
  seed: 1
