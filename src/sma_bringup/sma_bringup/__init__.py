"""What a ROS user brings up: the launch files and the composed executables (sim_mpc, bridge_mpc)."""
