"""The thermally constrained MPC of the SMA beam: QP, solver back ends, estimation, safety, node."""
