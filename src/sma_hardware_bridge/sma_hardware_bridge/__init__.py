"""The hardware bridge: a real rig (or the virtual one) on the graph in place of the simulator."""
