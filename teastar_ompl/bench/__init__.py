"""Benchmarks and reports: problem and planner-set files, OMPL benchmark runs, the paper's
Table 2."""
