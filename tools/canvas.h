// A small RGB raster with lines and discs, saved as PNG (uncompressed deflate
// blocks, so no image library is needed). For `pse render`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pse::tools {

struct Rgb {
  uint8_t r, g, b;
};

class Canvas {
 public:
  Canvas(int width, int height, Rgb background);

  void Line(double x0, double y0, double x1, double y1, Rgb color, double width = 1.0);
  void Disc(double cx, double cy, double radius, Rgb color);
  void Ring(double cx, double cy, double radius, Rgb color, double width = 1.5);
  void Rect(double x0, double y0, double x1, double y1, Rgb color);  // Filled.

  // Throws pse::Error if the file cannot be written.
  void WritePng(const std::string& path) const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void Blend(int x, int y, Rgb color, double alpha);
  int width_, height_;
  std::vector<uint8_t> pixels_;  // RGB rows.
};

}  // namespace pse::tools
