# fuzz/tachometer: defined by its owner.
