"""Parameter studies: many runs of the one run pipeline over axes of overrides and options
(`beh sweep`, docs/sweeps.md). axes -> plan -> engine (store, backends, execute) -> report."""
