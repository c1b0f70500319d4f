#include "ffrig/import/theta_export.hpp"

#include <fmt/format.h>
#include <matio.h>

#include <cctype>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "ffrig/import/recording.hpp"
#include "mat_file.hpp"

namespace ffrig::import {
namespace {

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (const char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

// The shortest decimal form that reads back as the same double, always a floating literal.
std::string c_double(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

// A C string literal: printable ASCII as is (but \, " and ? escaped: no trigraphs), every other
// byte as a three-digit octal escape (which cannot run into the next character).
std::string c_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\' || c == '"' || c == '?')
      out += '\\', out += ch;
    else if (c >= 0x20 && c < 0x7f)
      out += ch;
    else
      out += fmt::format("\\{:03o}", c);
  }
  return out + "\"";
}

// Text safe inside a /* */ comment on one line.
std::string c_comment(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || static_cast<unsigned char>(c) < 0x20) c = ' ';
  for (std::size_t p; (p = s.find("*/")) != std::string::npos;) s.replace(p, 2, "* /");
  return s;
}

std::string describe_psi(const std::vector<double>& psi) {
  std::vector<std::string> terms;
  for (std::size_t i = 0; i < psi.size(); ++i)
    terms.push_back(i == 0 ? fmt::format("{:.10g}", psi[i])
                           : fmt::format("{:+.10g} q^-{}", psi[i], i));
  return fmt::format("{}", fmt::join(terms, " "));
}

}  // namespace

std::string theta_unit(const BasisFunction& f, double Ts) {
  for (int n = 0; n <= 8; ++n) {
    if (difference_basis(f.name, n, Ts).psi.coefficients() != f.psi.coefficients()) continue;
    const int p = n - 2;  // kg s^(n-2)
    return p == 0 ? "kg" : p == 1 ? "kg s" : fmt::format("kg s^{}", p);
  }
  return "";
}

// phi_n = ((1 - q^-1)^n - 1) / Ts^n multiplies theta_a into the dimensionless A: [s^n].
std::string denominator_unit(const BasisFunction& f, double Ts) {
  for (int n = 1; n <= 8; ++n)
    if (denominator_difference(f.name, n, Ts).psi.coefficients() == f.psi.coefficients())
      return n == 1 ? "s" : fmt::format("s^{}", n);
  return "";
}

ThetaExport theta_export_for(const Basis& basis, double Ts) {
  ThetaExport t;
  t.Ts = Ts;
  for (std::size_t i = 0; i < basis.size(); ++i) {
    const BasisFunction& f = basis[i];
    const bool numerator = i < basis.numerator_size();
    t.names.push_back(f.name);
    t.units.push_back(numerator ? theta_unit(f, Ts) : denominator_unit(f, Ts));
    t.psi.push_back(f.psi.coefficients());
  }
  t.numerator_count = basis.rational() ? basis.numerator_size() : 0;
  return t;
}

void rational_coefficients(const ThetaExport& t, std::vector<double>& b, std::vector<double>& a) {
  const std::size_t nb = t.numerator_count > 0 ? t.numerator_count : t.psi.size();
  b.assign(1, 0.0);
  a.assign(1, 1.0);
  for (std::size_t i = 0; i < t.psi.size() && static_cast<Eigen::Index>(i) < t.theta.size(); ++i) {
    std::vector<double>& out = i < nb ? b : a;
    if (out.size() < t.psi[i].size()) out.resize(t.psi[i].size(), 0.0);
    for (std::size_t k = 0; k < t.psi[i].size(); ++k)
      out[k] += t.theta[static_cast<Eigen::Index>(i)] * t.psi[i][k];
  }
}

std::string theta_json(const ThetaExport& t) {
  std::vector<double> theta(t.theta.data(), t.theta.data() + t.theta.size());
  std::vector<std::string> hex;
  for (const double v : theta) hex.push_back(fmt::format("{:a}", v));
  nlohmann::json j = {{"names", t.names},   {"units", t.units},   {"theta", theta},
                      {"theta_hex", hex},   {"psi", t.psi},       {"Ts", t.Ts},
                      {"source", t.source}, {"method", t.method}, {"origin", t.origin}};
  if (t.numerator_count > 0) {
    std::vector<double> b, a;
    rational_coefficients(t, b, a);
    j["numerator_count"] = t.numerator_count;
    j["numerator"] = b;
    j["denominator"] = a;
  }
  return j.dump(1) + "\n";
}

std::string theta_c_header(const ThetaExport& t, const std::string& name) {
  if (!is_identifier(name))
    throw ImportError(fmt::format("--c-name '{}': not a C identifier", name));
  std::string upper = name;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::size_t n = t.names.size();
  std::string h;
  h += "/* theta for the feedforward Cff(theta) = sum_i psi_i(q^-1) theta_i, exported by\n";
  h += " * ffrig-export: u_ff(k) = sum_i " + name + "[i] * (psi_i r)(k) [N], r in [m].\n";
  h += " * source: " + c_comment(t.source) + "\n";
  h += " * " + c_comment(t.origin) + (t.method.empty() ? "" : ", method " + t.method) + "\n";
  h += " */\n";
  h += fmt::format("#ifndef {0}_H\n#define {0}_H\n\n", upper);
  h += fmt::format("#define {}_COUNT {}\n\n", upper, n);
  h += fmt::format(
      "/* [s] the sample time psi_i is built for */\nstatic const double {}_Ts = {};\n\n", name,
      c_double(t.Ts));
  h += fmt::format("static const double {}[{}_COUNT] = {{\n", name, upper);
  for (std::size_t i = 0; i < n; ++i)
    h += fmt::format("    {}, /* [{}] theta_{} [{}]: psi_{} = {} */\n",
                     c_double(t.theta[static_cast<Eigen::Index>(i)]), i, c_comment(t.names[i]),
                     t.units[i].empty() ? "N per unit of psi r" : t.units[i], c_comment(t.names[i]),
                     describe_psi(t.psi[i]));
  h += "};\n\n";
  auto strings = [&](const char* what, const std::vector<std::string>& v) {
    std::vector<std::string> literals;
    for (const std::string& s : v) literals.push_back(c_string(s));
    h += fmt::format("static const char *const {}_{}[{}_COUNT] = {{{}}};\n", name, what, upper,
                     fmt::join(literals, ", "));
  };
  strings("names", t.names);
  strings("units", t.units);
  if (t.numerator_count > 0) {
    std::vector<double> b, a;
    rational_coefficients(t, b, a);
    h += fmt::format(
        "\n/* Cff = B / A: theta[0 .. {0}_NUMERATOR_COUNT - 1] weigh B's psi_i, the rest A's "
        "phi_i\n"
        " * (A = 1 + sum phi_i theta_i). The filter, in q^-1: u_ff(k) = sum_i {1}_b[i] r(k - i)\n"
        " * - sum_(i >= 1) {1}_a[i] u_ff(k - i) [N], r in [m]; {1}_a[0] = 1. */\n",
        upper, name);
    h += fmt::format("#define {}_NUMERATOR_COUNT {}\n", upper, t.numerator_count);
    h += fmt::format("#define {}_B_LENGTH {}\n#define {}_A_LENGTH {}\n", upper, b.size(), upper,
                     a.size());
    auto coefficients = [&](const char* what, const char* len, const std::vector<double>& v) {
      std::vector<std::string> cs;
      for (const double x : v) cs.push_back(c_double(x));
      h += fmt::format("static const double {}_{}[{}_{}] = {{{}}};\n", name, what, upper, len,
                       fmt::join(cs, ", "));
    };
    coefficients("b", "B_LENGTH", b);
    coefficients("a", "A_LENGTH", a);
  }
  h += fmt::format("\n#endif /* {}_H */\n", upper);
  return h;
}

void write_theta_mat(const std::string& path, const ThetaExport& t, MatVersion version) {
  mat_t* mat = create_mat_file(path, version);
  std::string error;
  auto write = [&](const std::string& name, matvar_t* v) {
    if (error.empty() && (!v || Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE) != 0))
      error = fmt::format("{}: cannot write variable '{}'", path, name);
    if (v) Mat_VarFree(v);
  };
  auto doubles = [&](const char* name, std::vector<double> values) {
    std::size_t dims[2] = {values.size(), 1};
    write(name, Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, values.data(), 0));
  };
  // A char row (libmatio copies the data).
  auto text = [](const char* name, const std::string& s) {
    std::size_t dims[2] = {s.empty() ? 0u : 1u, s.size()};
    return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims,
                         const_cast<char*>(s.empty() ? "" : s.data()), 0);
  };
  auto cell = [&](const char* name, const std::vector<std::string>& v) {
    std::size_t dims[2] = {v.size(), 1};
    std::vector<matvar_t*> cells;
    for (const std::string& s : v) cells.push_back(text(nullptr, s));
    // libmatio copies the array of pointers; the cell then owns (and frees) the elements.
    write(name, Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, cells.data(), 0));
  };
  doubles("theta", std::vector<double>(t.theta.data(), t.theta.data() + t.theta.size()));
  doubles("Ts", {t.Ts});
  cell("names", t.names);
  cell("units", t.units);
  write("source", text("source", t.source));
  write("method", text("method", t.method));
  write("origin", text("origin", t.origin));
  if (t.numerator_count > 0) {
    std::vector<double> b, a;
    rational_coefficients(t, b, a);
    doubles("numerator_count", {static_cast<double>(t.numerator_count)});
    doubles("numerator", b);
    doubles("denominator", a);
  }
  for (std::size_t i = 0; i < t.names.size(); ++i) {
    const std::string var = "theta_" + t.names[i];
    if (is_identifier(var) && var.size() <= 63)
      doubles(var.c_str(), {t.theta[static_cast<Eigen::Index>(i)]});
  }
  Mat_Close(mat);
  if (!error.empty()) {
    std::remove(path.c_str());
    throw ImportError(error);
  }
}

}  // namespace ffrig::import
