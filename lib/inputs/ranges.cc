#include "lib/inputs/ranges.h"

#include <fmt/format.h>

namespace samara::inputs {

std::string OutsideRangeText(double value, const PlausibleRange& range) {
  return fmt::format("{:g} {} is outside the plausible range {:g} to {:g} {}", value, range.unit,
                     range.min, range.max, range.unit);
}

Status CheckRange(const CsvTable& table, std::string_view column, const std::vector<double>& values,
                  const PlausibleRange& range) {
  for (std::size_t row = 0; row < values.size(); ++row) {
    if (values[row] < range.min || values[row] > range.max) {
      return table.CellError(StatusCode::kOutOfRange, row, column,
                             OutsideRangeText(values[row], range));
    }
  }
  return Status::Ok();
}

}  // namespace samara::inputs
