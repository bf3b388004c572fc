# The ATI family: common/ (what both paths share: the XML reader, unit
# factors, the tool transform), daq/ (.cal calibration files and the DAQ
# path) and netft/ (the Net F/T box). daq/ and netft/ include common/ and
# never each other.
add_subdirectory(common)
add_subdirectory(daq)
add_subdirectory(netft)
