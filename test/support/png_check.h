// Checks a rendered figure: the PNG exists, has the expected size, and is
// not blank (enough pixels differ from the background, taken as the colour
// of the top-left pixel). Decodes with libpng's simplified API.
#pragma once

#include <png.h>

#include <cstdint>
#include <string>
#include <vector>

namespace samara::testing {

struct PngStats {
  bool ok = false;
  std::string error;
  int width = 0;
  int height = 0;
  long long differing_pixels = 0;  ///< pixels whose RGBA differs from the background
  double differing_fraction = 0.0;
};

inline PngStats ReadPngStats(const std::string& path) {
  PngStats s;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    s.error = path + ": " + image.message;
    return s;
  }
  image.format = PNG_FORMAT_RGBA;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) {
    s.error = path + ": " + image.message;
    png_image_free(&image);
    return s;
  }
  s.ok = true;
  s.width = static_cast<int>(image.width);
  s.height = static_cast<int>(image.height);
  const std::uint8_t* bg = pixels.data();
  const std::size_t n = static_cast<std::size_t>(s.width) * s.height;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = pixels.data() + 4 * i;
    if (p[0] != bg[0] || p[1] != bg[1] || p[2] != bg[2] || p[3] != bg[3]) ++s.differing_pixels;
  }
  s.differing_fraction = n > 0 ? static_cast<double>(s.differing_pixels) / n : 0.0;
  return s;
}

/// True when `path` is a PNG of width × height with more than
/// `min_fraction` of its pixels different from the background; otherwise
/// false with `why` set.
inline bool PngLooksDrawn(const std::string& path, int width, int height, double min_fraction,
                          std::string* why) {
  const PngStats s = ReadPngStats(path);
  if (!s.ok) {
    *why = s.error;
    return false;
  }
  if (s.width != width || s.height != height) {
    *why = path + ": " + std::to_string(s.width) + "x" + std::to_string(s.height) +
           " px, expected " + std::to_string(width) + "x" + std::to_string(height);
    return false;
  }
  if (!(s.differing_fraction > min_fraction)) {
    *why = path + ": only " + std::to_string(s.differing_pixels) +
           " pixels differ from the background";
    return false;
  }
  return true;
}

}  // namespace samara::testing
