# gpd3303: library target(s) defined by its owner.
