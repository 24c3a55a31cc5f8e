"""One run of a graph on the simulated LAURON: compile, bind to the DART plant, run, measure, plot.

This package sits above the pipeline's stages and composes them (compiler -> runtime -> sim, with
the controller's behaviours from walking). `compile` compiles a graph once (the one
`CompileError` when it does not), `sugar` turns the run options that change the graph into
overrides, `session.run_session(schedule, options)` is the one run pipeline that `beh run`, the
experiments, the benchmarks and the Python API (`behgraph.run`) all use. Metrics come from the
simulator's ground truth, never from the controller's sensors.
"""

MAX_SECONDS = 3600.0  # a run's simulated time at most: the trace is kept in memory

