# drivers/tachometer: defined by its owner.
