"""`sma study`: many cases of a scenario, each a lockstep closed loop of the controller core against
the plant, on a Dask cluster (spec, case, runner, plot)."""
