"""Measures of behaviour used by the tests and the benchmarks: scanning coverage, scan trials, motion metrics."""
