"""The live view: the running graph in Foxglove."""
