#include "silbench/io/png_io.h"

#include <libdeflate.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

namespace silbench::io {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

void Write(const std::string& path, int width, int height, int color_type, int bit_depth,
           const std::vector<png_bytep>& rows) {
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

void PutU32(std::string* s, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void Chunk(std::string* png, const char* type, const std::string& data) {
  PutU32(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = png->size();
  png->append(type, 4);
  png->append(data);
  PutU32(png, libdeflate_crc32(0, png->data() + start, png->size() - start));
}

// A PNG from big-endian sample rows: each row SUB-filtered, one zlib stream (libdeflate level 1).
std::string Encode(int width, int height, int bit_depth, int color_type, int bytes_per_pixel,
                   const std::vector<std::uint8_t>& samples) {
  const std::size_t row = static_cast<std::size_t>(width) * bytes_per_pixel;
  const std::size_t bpp = static_cast<std::size_t>(bytes_per_pixel);
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(height) * (row + 1));
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* in = samples.data() + static_cast<std::size_t>(y) * row;
    std::uint8_t* out = raw.data() + static_cast<std::size_t>(y) * (row + 1);
    out[0] = 1;  // SUB
    for (std::size_t i = 0; i < row; ++i) {
      out[1 + i] = static_cast<std::uint8_t>(in[i] - (i >= bpp ? in[i - bpp] : 0));
    }
  }
  struct Free {
    void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
  };
  std::unique_ptr<libdeflate_compressor, Free> c(libdeflate_alloc_compressor(1));
  if (!c) throw std::runtime_error("libdeflate: out of memory");
  std::string z(libdeflate_zlib_compress_bound(c.get(), raw.size()), '\0');
  const std::size_t n =
      libdeflate_zlib_compress(c.get(), raw.data(), raw.size(), z.data(), z.size());
  if (n == 0) throw std::runtime_error("libdeflate: compression failed");
  z.resize(n);
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  PutU32(&ihdr, static_cast<std::uint32_t>(width));
  PutU32(&ihdr, static_cast<std::uint32_t>(height));
  ihdr.push_back(static_cast<char>(bit_depth));
  ihdr.push_back(static_cast<char>(color_type));
  ihdr.append(3, '\0');  // deflate, adaptive filtering, no interlace
  Chunk(&png, "IHDR", ihdr);
  Chunk(&png, "IDAT", z);
  Chunk(&png, "IEND", std::string());
  return png;
}

}  // namespace

std::string EncodePngRgb8(const ImageRgb8& image) {
  if (image.channels != 3) throw std::logic_error("EncodePngRgb8 needs 3 channels");
  return Encode(image.width, image.height, 8, 2, 3, image.data);
}

std::string EncodePngGray16(const Image<std::uint16_t>& image) {
  if (image.channels != 1) throw std::logic_error("EncodePngGray16 needs 1 channel");
  std::vector<std::uint8_t> be(image.data.size() * 2);
  for (std::size_t i = 0; i < image.data.size(); ++i) {
    be[2 * i] = static_cast<std::uint8_t>(image.data[i] >> 8);
    be[2 * i + 1] = static_cast<std::uint8_t>(image.data[i] & 0xff);
  }
  return Encode(image.width, image.height, 16, 0, 2, be);
}

void WritePngRgb8(const std::string& path, const ImageRgb8& image) {
  if (image.channels != 3) throw std::logic_error("WritePngRgb8 needs 3 channels");
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(&image.data[image.Index(0, y)]);
  }
  Write(path, image.width, image.height, PNG_COLOR_TYPE_RGB, 8, rows);
}

void WritePngGray16(const std::string& path, const Image<std::uint16_t>& image) {
  if (image.channels != 1) throw std::logic_error("WritePngGray16 needs 1 channel");
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    rows[static_cast<std::size_t>(y)] =
        reinterpret_cast<png_bytep>(const_cast<std::uint16_t*>(&image.data[image.Index(0, y)]));
  }
  Write(path, image.width, image.height, PNG_COLOR_TYPE_GRAY, 16, rows);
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
    // NaN (no depth) and negatives are invalid (0); a NaN must not reach the cast.
    mm.data[i] = v > 0.0 ? static_cast<std::uint16_t>(std::min(v, 65535.0)) : 0;
  }
  return mm;
}

}  // namespace silbench::io
