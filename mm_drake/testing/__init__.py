"""What serves the tests and the benchmark: the plain numpy loop, a browser."""
