"""SYNTHETIC test data: the sample tests in ``bags/`` reconstructed from the paper's Table 3
(`generate`), in-memory records for checks of the fitter (`quick`), and rollovers from a
rigid-body physics engine as an independent source (`physics`, `physics_tests`)."""
