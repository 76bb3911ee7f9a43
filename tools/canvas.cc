#include "tools/canvas.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/error.h"

namespace pse::tools {
namespace {

uint32_t Crc32(const uint8_t* data, size_t n, uint32_t crc = 0xffffffffu) {
  static uint32_t table[256];
  static bool ready = false;
  if (!ready) {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      table[i] = c;
    }
    ready = true;
  }
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return crc;
}

void Put32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}

void Chunk(std::vector<uint8_t>& png, const char* type, const std::vector<uint8_t>& data) {
  Put32(png, static_cast<uint32_t>(data.size()));
  std::vector<uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png.insert(png.end(), body.begin(), body.end());
  Put32(png, Crc32(body.data(), body.size()) ^ 0xffffffffu);
}

// zlib stream of stored (uncompressed) deflate blocks.
std::vector<uint8_t> ZlibStored(const std::vector<uint8_t>& raw) {
  std::vector<uint8_t> out = {0x78, 0x01};
  size_t pos = 0;
  do {
    const size_t n = std::min<size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    out.push_back(last ? 1 : 0);
    out.push_back(static_cast<uint8_t>(n & 0xff));
    out.push_back(static_cast<uint8_t>(n >> 8));
    out.push_back(static_cast<uint8_t>(~n & 0xff));
    out.push_back(static_cast<uint8_t>((~n >> 8) & 0xff));
    out.insert(out.end(), raw.begin() + static_cast<long>(pos), raw.begin() + static_cast<long>(pos + n));
    pos += n;
  } while (pos < raw.size());
  uint32_t a = 1, b = 0;  // Adler-32.
  for (uint8_t c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  Put32(out, (b << 16) | a);
  return out;
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb bg) : width_(width), height_(height) {
  pixels_.resize(static_cast<size_t>(width * height * 3));
  for (size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = bg.r;
    pixels_[i + 1] = bg.g;
    pixels_[i + 2] = bg.b;
  }
}

void Canvas::Blend(int x, int y, Rgb c, double alpha) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || alpha <= 0) return;
  alpha = std::min(alpha, 1.0);
  uint8_t* p = &pixels_[static_cast<size_t>((y * width_ + x) * 3)];
  p[0] = static_cast<uint8_t>(p[0] + alpha * (c.r - p[0]));
  p[1] = static_cast<uint8_t>(p[1] + alpha * (c.g - p[1]));
  p[2] = static_cast<uint8_t>(p[2] + alpha * (c.b - p[2]));
}

void Canvas::Line(double x0, double y0, double x1, double y1, Rgb c, double w) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(len * 2));
  for (int s = 0; s <= steps; ++s) {
    const double t = double(s) / steps;
    Disc(x0 + t * (x1 - x0), y0 + t * (y1 - y0), w / 2, c);
  }
}

void Canvas::Disc(double cx, double cy, double r, Rgb c) {
  for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y)
    for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      Blend(x, y, c, r + 0.5 - d);  // Anti-aliased edge.
    }
}

void Canvas::Ring(double cx, double cy, double r, Rgb c, double w) {
  for (int y = static_cast<int>(cy - r - w); y <= static_cast<int>(cy + r + w); ++y)
    for (int x = static_cast<int>(cx - r - w); x <= static_cast<int>(cx + r + w); ++x) {
      const double d = std::abs(std::hypot(x + 0.5 - cx, y + 0.5 - cy) - r);
      Blend(x, y, c, w / 2 + 0.5 - d);
    }
}

void Canvas::Rect(double x0, double y0, double x1, double y1, Rgb c) {
  for (int y = static_cast<int>(std::min(y0, y1)); y <= static_cast<int>(std::max(y0, y1)); ++y)
    for (int x = static_cast<int>(std::min(x0, x1)); x <= static_cast<int>(std::max(x0, x1)); ++x) Blend(x, y, c, 1);
}

void Canvas::WritePng(const std::string& path) const {
  std::vector<uint8_t> raw;
  raw.reserve(static_cast<size_t>(height_ * (width_ * 3 + 1)));
  for (int y = 0; y < height_; ++y) {
    raw.push_back(0);  // Filter: none.
    raw.insert(raw.end(), pixels_.begin() + y * width_ * 3, pixels_.begin() + (y + 1) * width_ * 3);
  }
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> header;
  Put32(header, static_cast<uint32_t>(width_));
  Put32(header, static_cast<uint32_t>(height_));
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8-bit RGB.
  Chunk(png, "IHDR", header);
  Chunk(png, "IDAT", ZlibStored(raw));
  Chunk(png, "IEND", {});
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) throw Error("cannot write " + path);
}

}  // namespace pse::tools
