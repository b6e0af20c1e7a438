"""Speed benchmarks: each case measures figures side by side in one run (``python -m benchmarks``)."""
