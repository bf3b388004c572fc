# tachometer: library target(s) defined by its owner.
