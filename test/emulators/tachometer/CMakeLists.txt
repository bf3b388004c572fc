# emulators/tachometer: defined by its owner.
