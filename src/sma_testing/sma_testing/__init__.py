"""What the SMA beam packages' tests share; nothing here is imported by a node."""
