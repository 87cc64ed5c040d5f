// PNG through libpng, into io.hpp's atomic writer. libpng reports errors by longjmp, so
// the libpng calls live in one function whose frame holds nothing with a destructor.
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/render.hpp>

#include <png.h>

#include <csetjmp>
#include <ostream>
#include <string>
#include <vector>

namespace pointjet {
namespace {

void write_to_stream(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::ostream*>(png_get_io_ptr(png));
  out->write(reinterpret_cast<const char*>(data), std::streamsize(length));
}
void flush_stream(png_structp png) { static_cast<std::ostream*>(png_get_io_ptr(png))->flush(); }

// Returns false (after libpng's longjmp) when libpng failed.
bool encode(const Image& image, std::ostream& out, png_bytep* rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, &out, write_to_stream, flush_stream);
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 9);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void write_png(const Image& image, const std::string& path,
               const std::vector<std::string>& protected_paths) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != std::size_t(image.width) * std::size_t(image.height) * 3)
    throw InputError(path + ": the image's size does not match its pixels");
  std::vector<png_bytep> rows(std::size_t(image.height));
  for (std::size_t y = 0; y < rows.size(); ++y)
    rows[y] = const_cast<png_bytep>(image.rgb.data() + y * std::size_t(image.width) * 3);
  write_file_atomically(
      path,
      [&](std::ostream& out) {
        if (!encode(image, out, rows.data())) throw InputError(path + ": libpng failed to encode");
        if (!out) throw InputError(path + ": cannot write");
      },
      protected_paths);
}

}  // namespace pointjet
