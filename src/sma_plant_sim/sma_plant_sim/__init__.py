"""The plant simulator: the beam and wires of a scenario, stepped in lockstep or in real time."""
