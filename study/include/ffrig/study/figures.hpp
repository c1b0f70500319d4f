// Fig. 4-6 drawn with PLplot (its memcairo device: cairo and pango into memory) and written as
// PNG by libpng: a thin drawing layer over figure_data.hpp, which computes what they show.
// PLplot keeps global state: call these from one thread at a time.
#pragma once

#include <string>
#include <vector>

#include "ffrig/errors.hpp"
#include "ffrig/study/figure_data.hpp"

namespace ffrig::study {

/// A figure that could not be drawn or written (the message names the file).
class FigureError : public Error {
 public:
  using Error::Error;
};

/// The file names of Fig. 4, 5 and 6 in a study's output folder.
extern const char* const kFigureFiles[3];

/// Each @throws FigureError naming the file when it cannot be written (PLplot's own errors end
/// the process with exit 3, saying so).
void draw_fig4(const std::string& path, const Fig4Data& data);
/// Fig. 5 (spectrum false) or Fig. 6 (true: log frequency axis and grid).
void draw_error_figure(const std::string& path, const ErrorFigureData& data, bool spectrum);

/// The mathtext of figure_data's labels ("$\theta_\mathrm{a}$ [10$^{-5}$ kg s$^{2}$]") in
/// PLplot's text escapes (θ#da#u [10#u-5#d kg s#u2#d]); '#' elsewhere doubled.
std::string plplot_text(const std::string& mathtext);

/// rgba (width x height x 4 bytes, opaque) as an 8-bit RGB PNG at zlib level 1 (a third of the
/// time of the default level, for files ~1.3x larger). @throws FigureError naming path.
void write_png(const std::string& path, int width, int height, const unsigned char* rgba);

}  // namespace ffrig::study
