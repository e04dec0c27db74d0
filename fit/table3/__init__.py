"""The paper's Table 3 as an application of the model: recomputed from its own printed inputs and
parameters (`recompute`), and reproduced by fitting test setups (`refit`). Computation only; the
text and CSV are in `fit.present.table3_report`."""
