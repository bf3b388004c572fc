# emulators/odrive: defined by its owner.
