# drivers/ati_netft: defined by its owner.
