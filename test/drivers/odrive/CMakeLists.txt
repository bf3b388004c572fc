# drivers/odrive: defined by its owner.
