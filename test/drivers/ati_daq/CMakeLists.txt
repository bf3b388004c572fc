# drivers/ati_daq: defined by its owner.
