"""Independent models of the RMP, not the core: the references the tests check the core
against and the throughput benchmark's peers.

- :mod:`reference.numpy_rmp`: the same equations and integrator, vectorised in numpy
  (tests/test_numpy_reference.py: to a few ulps of the core).
- :mod:`reference.mujoco_rmp`: the mechanism built as a MuJoCo model
  (tests/test_mujoco_crosscheck.py, tests/test_centroidal.py).
"""
