"""Inference on the model: the constrained fit of one test (`fitter`, `setup_fit`), how sure it is
(`uncertainty`: bootstrap intervals and the trip-speed effect), and the trip speed from scene
evidence (`speed`). Pure numpy/scipy, SI units, no file I/O."""
