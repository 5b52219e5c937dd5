# Two simulated beams side by side, as two_beams.launch.py, from YAML:
#   ros2 launch sma_bringup two_beams.launch.yaml scenario:=paper-simulation bag_root:=runs/two
launch:
  - arg: {name: scenario, default: paper-simulation, description: "every beam's scenario"}
  - arg: {name: bag_root, default: runs/two_beams, description: "each beam's bag goes into BAG_ROOT/BEAM"}
  - group:
      - push-ros-namespace: {namespace: beam1}
      - include:
          file: "$(find-pkg-share sma_bringup)/launch/sim_mpc.launch.py"
          arg:
            - {name: scenario, value: "$(var scenario)"}
            - {name: bag, value: "$(var bag_root)/beam1"}
  - group:
      - push-ros-namespace: {namespace: beam2}
      - include:
          file: "$(find-pkg-share sma_bringup)/launch/sim_mpc.launch.py"
          arg:
            - {name: scenario, value: "$(var scenario)"}
            - {name: bag, value: "$(var bag_root)/beam2"}
