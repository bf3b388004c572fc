# drivers/io: defined by its owner.
