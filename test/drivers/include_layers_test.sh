#!/bin/sh
# An instrument family under drivers/ includes only the shared layers below
# it (drivers/interfaces, drivers/io, drivers/common) and its own folder;
# inside drivers/ati, daq/ and netft/ share ati/common/ and never include
# each other. Fails naming every include that breaks this.
#   test/drivers/include_layers_test.sh [SOURCE_ROOT]
cd "${1:-.}" || exit 2
families="ati odrive gpd3303 power_module tachometer"
status=0
for f in $families; do
  bad=$(grep -rn '#include "drivers/' "drivers/$f" |
        grep -v -e '"drivers/interfaces/' -e '"drivers/io/' -e '"drivers/common/' -e "\"drivers/$f/")
  if [ -n "$bad" ]; then echo "$bad"; status=1; fi
done
for sub in daq netft; do
  other=$([ "$sub" = daq ] && echo netft || echo daq)
  bad=$(grep -rn "#include \"drivers/ati/$other/" "drivers/ati/$sub" "drivers/ati/common")
  if [ -n "$bad" ]; then echo "$bad"; status=1; fi
done
bad=$(grep -rn '#include "drivers/' drivers/common drivers/io drivers/interfaces |
      grep -v -e '"drivers/interfaces/' -e '"drivers/io/' -e '"drivers/common/')
if [ -n "$bad" ]; then echo "$bad"; status=1; fi
[ $status -eq 0 ] && echo "include layers: no instrument folder includes a sibling"
exit $status
