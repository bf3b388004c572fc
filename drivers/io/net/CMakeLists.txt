# io/net: library target(s) defined by its owner.
