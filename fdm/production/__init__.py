"""Production runs of suspension dynamics (Sections 3.3, 6-7): the time loop and relocation
(`dynamics`), the region-A measurements of Eqs. 27-29 (`region`), time-series statistics
(`statistics`), resumable runs that own their folder (`run`, `run_folder`, `checkpoint`),
sweeps of runs on dask (`sweep`) and their reports. They drive the core solver
(`fdm.solver.Solver`) and never the other way round."""
