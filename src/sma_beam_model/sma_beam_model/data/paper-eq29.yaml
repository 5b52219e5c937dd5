# The identified models of the paper, eq. 29 (Takacs et al., "Model predictive control of SMA
# actuated vibration with thermal constraints"): continuous state matrices Gamma and input
# matrices Psi of the deformation model (eq. 2) and the thermal model (eq. 5).
format: sma-beam-model/1
name: paper-eq29
provenance: >-
  Paper eq. 29: deformation and thermal models identified by iterative prediction-error
  minimisation from a 300 s chirp (8 V peak, 1-15 Hz) sampled at 1 ms, re-sampled to 10 ms.
deformation:
  time: continuous
  units: {state: [m, m/s], input: V, output: [m]}
  A: [[0.0, 1.0], [-2653.0, -2.727e-1]]
  B: [[0.0], [8.979e-4]]
  C: [[1.0, 0.0]]
thermal:
  time: continuous
  units: {state: [W, K], input: V, output: [W, K]}
  A: [[0.0, 0.0], [1.004, -2.909e-2]]
  B: [[1.830], [0.0]]
  C: [[1.0, 0.0], [0.0, 1.0]]
