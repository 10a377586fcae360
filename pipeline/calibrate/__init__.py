"""Calibrate stage (paper §4.1): features, invariant descriptors, prior-gated matching."""
