"""Training, evaluation and benchmarking of balance policies for RMPBalance-v0."""
