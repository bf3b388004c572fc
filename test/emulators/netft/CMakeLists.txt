# emulators/netft: defined by its owner.
