"""Benchmarks and reports: problem and planner-set files, OMPL benchmark runs, the paper's
Table 2."""

__all__: list[str] = []  # its modules are imported by name
