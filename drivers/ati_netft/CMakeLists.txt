# ati_netft: library target(s) defined by its owner.
