"""Studies run from the command line: open-water swimming, the wall study, and solver benchmarks."""
