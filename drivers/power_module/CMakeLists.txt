# power_module: library target(s) defined by its owner.
