// cff_response.csv: the rational basis's figure data (cff_response.hpp), for scripts/cff_plots.py.
#include <fmt/format.h>

#include <fstream>

#include "ffrig/errors.hpp"
#include "ffrig/study/outputs.hpp"

namespace ffrig::study {

void write_cff_response_csv(const std::string& dir, const CffResponse& c) {
  const std::string path = dir + "/cff_response.csv";
  std::ofstream f(path);
  if (!f) throw Error("cannot write " + path);
  f << "frequency_hz,inverse_plant";
  for (const std::string& name : c.names) f << ",rational_" << name;
  f << ",polynomial\n";
  for (std::size_t k = 0; k < c.frequency.size(); ++k) {
    f << fmt::format("{:.9e},{:.17g}", c.frequency[k], c.inverse_plant[k]);
    for (const std::vector<double>& line : c.rational) f << fmt::format(",{:.17g}", line[k]);
    f << fmt::format(",{:.17g}\n", c.polynomial[k]);
  }
  if (!f) throw Error("cannot write " + path);
}

}  // namespace ffrig::study
