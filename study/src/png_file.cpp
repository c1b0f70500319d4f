// write_png (figures.hpp): the figures' PNG files by libpng, at a compression level of our choice
// (cairo's own writer has none, and its default level was a third of Fig. 4's time).
#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <vector>

#include "ffrig/study/figures.hpp"

namespace ffrig::study {

namespace {

struct File {
  FILE* f = nullptr;
  ~File() {
    if (f) std::fclose(f);
  }
};

struct Writer {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~Writer() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};

}  // namespace

void write_png(const std::string& path, int width, int height, const unsigned char* rgba) {
  File file;
  file.f = std::fopen(path.c_str(), "wb");
  if (!file.f) throw FigureError("cannot write " + path);
  Writer w;
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (w.png) w.info = png_create_info_struct(w.png);
  if (!w.png || !w.info) throw FigureError("cannot encode " + path + " (libpng)");
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[static_cast<std::size_t>(y)] =
        const_cast<png_bytep>(rgba + static_cast<std::size_t>(y) * width * 4);
  // libpng reports its errors by longjmp: nothing with a destructor lives between here and it.
  if (setjmp(png_jmpbuf(w.png))) throw FigureError("cannot write " + path + " (libpng)");
  png_init_io(w.png, file.f);
  png_set_compression_level(w.png, 1);
  png_set_IHDR(w.png, w.info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(w.png, w.info);
  png_set_filler(w.png, 0, PNG_FILLER_AFTER);  // the rows are RGBA: the alpha byte dropped
  png_write_image(w.png, rows.data());
  png_write_end(w.png, nullptr);
  if (std::fflush(file.f) != 0 || std::ferror(file.f)) throw FigureError("cannot write " + path);
  const int rc = std::fclose(file.f);
  file.f = nullptr;
  if (rc != 0) throw FigureError("cannot write " + path);
}

}  // namespace ffrig::study
