"""The thesis algorithms as pure functions on numpy arrays (no I/O, no simulator)."""
