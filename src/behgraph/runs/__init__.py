"""One run of a graph on the simulated LAURON: compile, bind to the DART plant, run, measure, plot.

This package sits above the pipeline's stages and composes them (compiler -> runtime -> sim, with
the controller's behaviours from walking): `beh run` and `beh experiment` both use it. Metrics
come from the simulator's ground truth, never from the controller's sensors.
"""
