"""Benchmarks: throughput against the peers (:mod:`reference`), the bad-input audit, the
configuration and rendering overheads, and the PPO recipes side by side."""
