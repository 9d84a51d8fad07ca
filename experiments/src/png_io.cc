#include "silbench/experiments/png_io.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

namespace silbench::experiments {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

void Write(const std::string& path, int width, int height, int color_type, int bit_depth,
           const std::vector<png_bytep>& rows, PngSpeed speed) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) throw std::runtime_error("cannot write " + path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng failed writing " + path);
  }
  png_init_io(png, f.get());
  png_set_compression_level(png, 1);  // noisy frames hardly compress; favour speed
  if (speed == PngSpeed::kFast) png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);  // our samples are little-endian
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(f.get()) != 0) throw std::runtime_error("cannot write " + path);
}

struct Decoded {
  int width = 0;
  int height = 0;
  int color_type = 0;
  int bit_depth = 0;
  std::vector<std::uint8_t> bytes;
};

Decoded Read(const std::string& path) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw std::runtime_error("cannot open " + path);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  Decoded d;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw std::runtime_error("invalid PNG: " + path);
  }
  png_init_io(png, f.get());
  png_read_info(png, info);
  d.width = static_cast<int>(png_get_image_width(png, info));
  d.height = static_cast<int>(png_get_image_height(png, info));
  d.color_type = png_get_color_type(png, info);
  d.bit_depth = png_get_bit_depth(png, info);
  if (d.bit_depth == 16) png_set_swap(png);
  png_read_update_info(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  d.bytes.resize(row_bytes * static_cast<std::size_t>(d.height));
  std::vector<png_bytep> rows(static_cast<std::size_t>(d.height));
  for (int y = 0; y < d.height; ++y)
    rows[static_cast<std::size_t>(y)] = d.bytes.data() + row_bytes * static_cast<std::size_t>(y);
  png_read_image(png, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  return d;
}

}  // namespace

void WritePngRgb8(const std::string& path, const ImageRgb8& image, PngSpeed speed) {
  if (image.channels != 3) throw std::logic_error("WritePngRgb8 needs 3 channels");
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(&image.data[image.Index(0, y)]);
  }
  Write(path, image.width, image.height, PNG_COLOR_TYPE_RGB, 8, rows, speed);
}

void WritePngGray16(const std::string& path, const Image<std::uint16_t>& image, PngSpeed speed) {
  if (image.channels != 1) throw std::logic_error("WritePngGray16 needs 1 channel");
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    rows[static_cast<std::size_t>(y)] =
        reinterpret_cast<png_bytep>(const_cast<std::uint16_t*>(&image.data[image.Index(0, y)]));
  }
  Write(path, image.width, image.height, PNG_COLOR_TYPE_GRAY, 16, rows, speed);
}

ImageRgb8 ReadPngRgb8(const std::string& path) {
  const Decoded d = Read(path);
  if (d.color_type != PNG_COLOR_TYPE_RGB || d.bit_depth != 8) {
    throw std::runtime_error(path + ": expected an 8-bit RGB PNG");
  }
  ImageRgb8 img(d.width, d.height, 3);
  img.data = d.bytes;
  return img;
}

Image<std::uint16_t> ReadPngGray16(const std::string& path) {
  const Decoded d = Read(path);
  if (d.color_type != PNG_COLOR_TYPE_GRAY || d.bit_depth != 16) {
    throw std::runtime_error(path + ": expected a 16-bit grey PNG");
  }
  Image<std::uint16_t> img(d.width, d.height, 1);
  std::memcpy(img.data.data(), d.bytes.data(), img.data.size() * 2);
  return img;
}

Image<std::uint16_t> DepthToMillimetres(const DepthImage& depth) {
  Image<std::uint16_t> mm(depth.width, depth.height, 1);
  for (std::size_t i = 0; i < depth.data.size(); ++i) {
    const double v = std::round(static_cast<double>(depth.data[i]) * 1000.0);
    mm.data[i] = static_cast<std::uint16_t>(std::clamp(v, 0.0, 65535.0));
  }
  return mm;
}

}  // namespace silbench::experiments
