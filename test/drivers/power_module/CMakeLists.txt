# drivers/power_module: defined by its owner.
