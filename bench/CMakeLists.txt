# Benchmarks: built by scripts/test, run by scripts/bench (see README).
