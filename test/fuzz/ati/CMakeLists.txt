# fuzz/ati: defined by its owner.
