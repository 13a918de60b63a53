// Decodes a PNG written by mimic.learners.plot back into pixels (cairo's reader), so tests check
// what was drawn rather than that a file exists.
#pragma once
#include <cairo.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "../../test_scratch.h"

namespace png_probe {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint32_t> px;  // (height x width) 0x00RRGGBB
  [[nodiscard]] std::uint32_t at(int x, int y) const { return px[static_cast<std::size_t>(y) * width + x]; }
};

inline Image load(const std::string& path) {
  Image img;
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    img.width = cairo_image_surface_get_width(s);
    img.height = cairo_image_surface_get_height(s);
    const int stride = cairo_image_surface_get_stride(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    for (int y = 0; y < img.height; ++y) {
      const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
      for (int x = 0; x < img.width; ++x) img.px.push_back(row[x] & 0xFFFFFFu);
    }
  }
  cairo_surface_destroy(s);
  return img;
}

// True when `c` is within `tol` per channel of (r, g, b) in 0..255.
inline bool near(std::uint32_t c, int r, int g, int b, int tol = 12) {
  const int cr = static_cast<int>((c >> 16) & 255), cg = static_cast<int>((c >> 8) & 255),
            cb = static_cast<int>(c & 255);
  return std::abs(cr - r) <= tol && std::abs(cg - g) <= tol && std::abs(cb - b) <= tol;
}

// Rows of column x whose pixel is near (r, g, b).
inline std::vector<int> rows_with(const Image& img, int x, int r, int g, int b) {
  std::vector<int> out;
  for (int y = 0; y < img.height; ++y)
    if (near(img.at(x, y), r, g, b)) out.push_back(y);
  return out;
}

// Pixels of the whole image near (r, g, b).
inline int count(const Image& img, int r, int g, int b) {
  int n = 0;
  for (auto c : img.px) n += near(c, r, g, b) ? 1 : 0;
  return n;
}

// This process's scratch folder under the temp dir, removed when the test program ends.
inline std::filesystem::path scratch_root() { return test_scratch::per_process("mimic-plot-test"); }

}  // namespace png_probe
