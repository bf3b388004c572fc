# fuzz/gpd3303: defined by its owner.
