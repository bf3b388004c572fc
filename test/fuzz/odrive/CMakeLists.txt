# fuzz/odrive: defined by its owner.
