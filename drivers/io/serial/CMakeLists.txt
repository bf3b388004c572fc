# io/serial: library target(s) defined by its owner.
