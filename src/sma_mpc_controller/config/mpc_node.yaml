# Parameters of mpc_node (ros2 run sma_mpc_controller mpc_node --ros-args --params-file this-file).
# Every value left out takes its default from the scenario; NaN removes a limit. Keyed `/**`, so the
# file applies whatever the node's namespace or name (a second beam in /beam2, a remapped name).
/**:
  ros__parameters:
    scenario: paper-simulation
    solver: daqp
    stale_after_ticks: 5
    max_shifted_ticks: 3
