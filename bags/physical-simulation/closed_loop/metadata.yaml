rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  relative_file_paths:
  - closed_loop.mcap
  duration:
    nanoseconds: 30000000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 18003
  topics_with_message_count:
  - topic_metadata:
      name: /wire_temperature
      type: sensor_msgs/msg/Temperature
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_72514a14126ab9f8a9abec974c78e5610a367b59db5da355ff1fb982d5bad4b8
    message_count: 3000
  - topic_metadata:
      name: /wire_power
      type: sma_interfaces/msg/WirePower
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_29a53a6736332b652a8ade1d99106bba9e12138a88ff0e09c0fbd13e41b7c584
    message_count: 3000
  - topic_metadata:
      name: /tip_deflection
      type: sma_interfaces/msg/TipDeflection
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_5cc96605c0616b35f770128a6cc1631294e61c6d604e7e9c02256851a0d21743
    message_count: 3000
  - topic_metadata:
      name: /shield_status
      type: sma_interfaces/msg/ShieldStatus
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_e02816679f58c4b1c678fcd9e69405fefcbfc9c3e7c41d44883dc5cbf99a5e18
    message_count: 1
  - topic_metadata:
      name: /voltage_command
      type: sma_interfaces/msg/VoltageCommand
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_60cce77c2a5d51f5439e3b6e04b959922f2ffe4c6d6aa0a7ba6f038a737726e8
    message_count: 3001
  - topic_metadata:
      name: /mpc_diagnostics
      type: sma_interfaces/msg/MpcDiagnostics
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_05c768d6000ea19d3e899fcd5af5cdeee2f07f04a6400488ef25223cac677606
    message_count: 3000
  - topic_metadata:
      name: /mpc_settings
      type: sma_interfaces/msg/ControllerSettings
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 100
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_d77ca270b7813bf5a322512b855b8569f2e1f7cf86553dc8c91e38b6b35a8c00
    message_count: 1
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
    message_count: 3000
  compression_format: ''
  compression_mode: ''
  files:
  - path: closed_loop.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 30000000000
    message_count: 18003
  custom_data:
    sma.run: closed_loop
    sma.scenario: "format: sma-scenario/1\nname: physical-simulation\ndescription:\
      \ paper-simulation on Joule-heated wires, with the Joule thermal model\n  in\
      \ the MPC\nmodel: paper-eq29\nsample_time_s: 0.01\nduration_s: 30.0\nambient_temperature_c:\
      \ 22.0\nmode: closed_loop\ncontroller:\n  horizon: 10\n  output_weight: 1.0\n\
      \  input_weight: 1.0e-09\n  voltage_min_v: -8.0\n  voltage_max_v: 8.0\n  temperature_min_c:\
      \ 50.0\n  temperature_max_c: 55.0\n  power_min_w: null\n  power_max_w: null\n\
      \  soft_state_limits: true\n  offset_free: false\nthermal:\n  kind: joule\n\
      initial:\n  deflection_m: 0.005\n  velocity_m_s: 0.0\n  temperature_c: 50.0\n\
      \  power_w: 0.0\nchirp: null\nplant:\n  kind: physical\n  step_s: 0.001\n  deflection_noise_m:\
      \ 2.0e-06\n  temperature_noise_c: 0.02\n  power_noise_w: 0.002\n  seed: 29\n\
      \  amplifier_limit_v: null\n  wire_guard: true\n  mismatch:\n    deformation_gain:\
      \ 0.0\n    natural_frequency: 0.0\n    damping: 0.0\n    positive_wire:\n  \
      \    resistance: 0.0\n      heat_capacity: 0.0\n      cooling: 0.0\n    negative_wire:\n\
      \      resistance: 0.0\n      heat_capacity: 0.0\n      cooling: 0.0\n    ambient_k:\
      \ 0.0\n  disturbance:\n    sensor_offset_m: 0.0\n    force_static_m: 0.0\n \
      \   force_start_s: 0.0\n    impulse_m_s: 0.0\n    impulse_time_s: 0.0\n    extra_deflection_noise_m:\
      \ 0.0\n    extra_temperature_noise_c: 0.0\n"
    sma.model: "# The identified models of the paper, eq. 29 (Takacs et al., \"Model\
      \ predictive control of SMA\n# actuated vibration with thermal constraints\"\
      ): continuous state matrices Gamma and input\n# matrices Psi of the deformation\
      \ model (eq. 2) and the thermal model (eq. 5).\nformat: sma-beam-model/1\nname:\
      \ paper-eq29\nprovenance: >-\n  Paper eq. 29: deformation and thermal models\
      \ identified by iterative prediction-error\n  minimisation from a 300 s chirp\
      \ (8 V peak, 1-15 Hz) sampled at 1 ms, re-sampled to 10 ms.\ndeformation:\n\
      \  time: continuous\n  units: {state: [m, m/s], input: V, output: [m]}\n  A:\
      \ [[0.0, 1.0], [-2653.0, -2.727e-1]]\n  B: [[0.0], [8.979e-4]]\n  C: [[1.0,\
      \ 0.0]]\nthermal:\n  time: continuous\n  units: {state: [W, K], input: V, output:\
      \ [W, K]}\n  A: [[0.0, 0.0], [1.004, -2.909e-2]]\n  B: [[1.830], [0.0]]\n  C:\
      \ [[1.0, 0.0], [0.0, 1.0]]\n"
    sma.recorder: '{"/clock": {"received": 3000, "dropped": 0}, "/mpc_diagnostics":
      {"received": 3000, "dropped": 0}, "/mpc_settings": {"received": 1, "dropped":
      0}, "/shield_status": {"received": 1, "dropped": 0}, "/tip_deflection": {"received":
      3000, "dropped": 0}, "/voltage_command": {"received": 3001, "dropped": 0}, "/wire_power":
      {"received": 3000, "dropped": 0}, "/wire_temperature": {"received": 3000, "dropped":
      0}}'
  ros_distro: jazzy
