// The wing-geometry table (`sysid wing --geometry`, `model wing
// --geometry`): `wing,r,chord` rows, each wing's stations together, root to
// tip. Errors name file:line and the column.
#pragma once

#include <string>
#include <vector>

#include "lib/common/csv_reader.h"
#include "lib/common/status.h"
#include "lib/models/wing_geometry.h"

namespace samara::inputs {

/// A wing geometry with the first CSV line of its stations.
struct LoadedWing {
  models::WingGeometry geometry;
  int first_line = 0;
};

/// Every wing of a geometry table, in order of first appearance.
struct WingGeometryTable {
  std::string source;  ///< the file, as errors name it
  std::vector<LoadedWing> wings;

  /// The wing called `name`, or nullptr.
  const LoadedWing* Find(const std::string& name) const;
  /// The names, comma-separated, for "(found: w1, w2)" messages.
  std::string Names() const;
  std::vector<models::WingGeometry> Geometries() const;
};

/// A wing's stations must be consecutive rows, root → tip (r strictly
/// increasing), r and chord within ranges::kRadius, kChord, some chord > 0,
/// at least 2 stations.
Result<WingGeometryTable> LoadWingGeometry(const CsvTable& table);
/// Reads and loads the file `path`.
Result<WingGeometryTable> LoadWingGeometry(const std::string& path);

}  // namespace samara::inputs
