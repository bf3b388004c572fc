# ati_daq: library target(s) defined by its owner.
