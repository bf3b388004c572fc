#include "lib/inputs/wing_geometry.h"

#include <utility>

#include <fmt/format.h>

#include "lib/inputs/ranges.h"

namespace samara::inputs {

const LoadedWing* WingGeometryTable::Find(const std::string& name) const {
  for (const LoadedWing& wing : wings) {
    if (wing.geometry.name() == name) return &wing;
  }
  return nullptr;
}

std::string WingGeometryTable::Names() const {
  std::string names;
  for (const LoadedWing& wing : wings) {
    if (!names.empty()) names += ", ";
    names += wing.geometry.name();
  }
  return names;
}

std::vector<models::WingGeometry> WingGeometryTable::Geometries() const {
  std::vector<models::WingGeometry> geometries;
  for (const LoadedWing& wing : wings) geometries.push_back(wing.geometry);
  return geometries;
}

Result<WingGeometryTable> LoadWingGeometry(const CsvTable& table) {
  Result<std::vector<std::string>> names = table.RequireStringColumn("wing");
  if (!names.ok()) return names.status();
  Result<std::vector<double>> r = table.RequireColumn("r", ColumnCheck::kNonNegative);
  if (!r.ok()) return r.status();
  Result<std::vector<double>> chord = table.RequireColumn("chord", ColumnCheck::kNonNegative);
  if (!chord.ok()) return chord.status();
  // Both columns are numbers before either is checked for range.
  SAMARA_RETURN_IF_ERROR(CheckRange(table, "r", *r, ranges::kRadius));
  SAMARA_RETURN_IF_ERROR(CheckRange(table, "chord", *chord, ranges::kChord));

  WingGeometryTable out;
  out.source = table.source();
  std::size_t row = 0;
  while (row < names->size()) {
    const std::string& name = (*names)[row];
    if (const LoadedWing* done = out.Find(name)) {
      return table.CellError(
          StatusCode::kInvalidArgument, row, "wing",
          fmt::format("stations of wing '{}' resume after another wing's (they started on "
                      "line {}); keep each wing's stations together, root to tip",
                      name, done->first_line));
    }
    const std::size_t first = row;
    std::vector<double> wing_r, wing_chord;
    for (; row < names->size() && (*names)[row] == name; ++row) {
      if (!wing_r.empty() && !((*r)[row] > wing_r.back())) {
        return table.CellError(StatusCode::kOutOfRange, row, "r",
                               fmt::format("{} m is not beyond the previous station ({} m) of "
                                           "wing '{}'; list stations root to tip",
                                           (*r)[row], wing_r.back(), name));
      }
      wing_r.push_back((*r)[row]);
      wing_chord.push_back((*chord)[row]);
    }
    if (wing_r.size() < 2) {
      return table.CellError(
          StatusCode::kInvalidArgument, first, "wing",
          fmt::format("wing '{}' has 1 station; it needs at least 2 (root and tip)", name));
    }
    Result<models::WingGeometry> geometry =
        models::WingGeometry::FromStations(name, std::move(wing_r), std::move(wing_chord));
    if (!geometry.ok()) {
      return Status(geometry.status().code(),
                    fmt::format("{}: {}", table.Where(first), geometry.status().message()));
    }
    out.wings.push_back({std::move(geometry).value(), table.line(first)});
  }
  return out;
}

Result<WingGeometryTable> LoadWingGeometry(const std::string& path) {
  Result<CsvTable> table = CsvTable::ReadFile(path);
  if (!table.ok()) return table.status();
  return LoadWingGeometry(*table);
}

}  // namespace samara::inputs
