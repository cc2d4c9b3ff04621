"""Peer implementations of the RMP physics (not the core), for the throughput benchmark."""
