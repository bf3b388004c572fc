# odrive: library target(s) defined by its owner.
