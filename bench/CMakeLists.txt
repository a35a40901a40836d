# Benchmarks live here (issue 4), not in timed tests.
