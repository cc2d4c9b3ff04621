"""Throughput benchmarks and the peers the Rust core is timed against."""
