# Parameters of plant_sim_node (ros2 run sma_plant_sim plant_sim_node --ros-args --params-file this-file).
# Keyed `/**`, so the file applies in any namespace.
/**:
  ros__parameters:
    scenario: paper-simulation
    lockstep: true       # false: real time on a wall timer
    open_loop: false
    plant_kind: ""       # "": the scenario's; linear (eq. 29) or physical (Joule heating u^2/R)
    autostart: false     # true: start at once; else: ros2 service call /plant_sim/start std_srvs/srv/Trigger
