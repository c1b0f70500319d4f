#include "ffrig/import/csv_recording.hpp"

#include <csv.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>

#include "ffrig/regular_file.hpp"

namespace ffrig::import {
namespace {

// [bytes] A recording is read whole: 10 million rows (CsvOptions::max_rows) of ~100 bytes.
constexpr std::int64_t kMaxRecordingBytes = std::int64_t{1} << 30;

std::string trimmed(std::string s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

// The parser's state between libcsv's callbacks: the header's names, then the wanted columns'
// values row by row. The first problem is kept and the rest of the file ignored.
class CsvTable {
 public:
  CsvTable(Recording& rec, const SignalNames& names, std::int64_t max_rows)
      : rec_(rec), names_(names), max_rows_(max_rows) {}

  void field(const char* text, std::size_t len) {
    if (error_) return;
    if (header_) {
      std::string name = trimmed(std::string(text, len));
      // A UTF-8 byte order mark (spreadsheets write one) is not part of the first name.
      if (header_names_.empty() && name.rfind("\xEF\xBB\xBF", 0) == 0) name = name.substr(3);
      header_names_.push_back(name);
      return;
    }
    const std::size_t col = field_++;
    if (col >= wanted_.size() || !wanted_[col]) return;
    Signal& s = *wanted_[col];
    const std::string value = trimmed(std::string(text, len));
    const std::size_t row = s.values.size();
    if (value.empty()) {
      fail(fmt::format("{}: no value (the columns have different lengths, or a value is missing)",
                       where(s, row)));
      return;
    }
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end != value.c_str() + value.size()) {
      fail(fmt::format("{}: '{}' is not a number", where(s, row), value));
      return;
    }
    if (!std::isfinite(v)) {
      fail(fmt::format("{}: '{}' is not finite (NaN or Inf)", where(s, row), value));
      return;
    }
    s.values.push_back(v);
  }

  void row_end() {
    ++line_rows_;
    if (error_) return;
    if (header_) {
      header_ = false;
      header_line_ = line_;
      bind_columns();
      return;
    }
    const std::size_t row = rec_.lines.size();
    if (field_ < header_names_.size()) {
      // Which wanted column got no field in this row: the first one past the fields given.
      std::string missing;
      for (std::size_t c = field_; c < header_names_.size() && missing.empty(); ++c)
        if (c < wanted_.size() && wanted_[c]) missing = wanted_[c]->name;
      if (!missing.empty()) {
        Signal probe;
        probe.name = missing;
        fail(
            fmt::format("{}: no value: the row has {} fields, the header {} (the columns have "
                        "different lengths)",
                        where(probe, row), field_, header_names_.size()));
        return;
      }
    } else if (field_ > header_names_.size()) {
      fail(fmt::format("{}: line {} (row {}) has {} fields, the header (line {}) names {}",
                       rec_.file, line_, row + 1, field_, header_line_, header_names_.size()));
      return;
    }
    rec_.lines.push_back(line_);
    field_ = 0;
    if (static_cast<std::int64_t>(rec_.lines.size()) > max_rows_)
      fail(fmt::format("{}: line {}: more than {} data rows ([lcm] max_samples)", rec_.file, line_,
                       max_rows_));
  }

  void set_line(long line) { line_ = line; }
  void fail(std::string what) {
    if (!error_) error_ = std::move(what);
  }
  const std::optional<std::string>& error() const { return error_; }
  bool header_seen() const { return !header_; }

  static void on_field(void* text, std::size_t len, void* self) {
    static_cast<CsvTable*>(self)->field(static_cast<const char*>(text), len);
  }
  static void on_row(int, void* self) { static_cast<CsvTable*>(self)->row_end(); }

 private:
  std::string where(const Signal& s, std::size_t row) const {
    return fmt::format("{}: column '{}', row {} (line {})", rec_.file, s.name, row + 1, line_);
  }

  void bind_columns() {
    wanted_.assign(header_names_.size(), nullptr);
    for (std::size_t i = 0; i < header_names_.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (!header_names_[i].empty() && header_names_[i] == header_names_[j])
          return fail(fmt::format("{}: line {}: column '{}' is named twice (columns {} and {})",
                                  rec_.file, line_, header_names_[i], j + 1, i + 1));
    struct Want {
      Signal* signal;
      const std::string* name;
      bool required;
    };
    const Want wants[] = {{&rec_.t, &names_.t, false},
                          {&rec_.r, &names_.r, true},
                          {&rec_.y, &names_.y, true},
                          {&rec_.e, &names_.e, false},
                          {&rec_.u, &names_.u, false}};
    for (const Want& w : wants) {
      w.signal->name = *w.name;
      for (std::size_t i = 0; i < header_names_.size(); ++i)
        if (!w.name->empty() && header_names_[i] == *w.name) {
          if (wanted_[i])
            return fail(
                fmt::format("{}: column '{}' is asked for as two signals", rec_.file, *w.name));
          wanted_[i] = w.signal;
          w.signal->present = true;
        }
      if (w.required && !w.signal->present)
        return fail(
            fmt::format("{}: no column '{}' in the header (line {}: {}); name the "
                        "column with --{}-name",
                        rec_.file, *w.name, line_, fmt::join(header_names_, ", "),
                        w.signal == &rec_.r ? "r" : "y"));
    }
  }

  Recording& rec_;
  const SignalNames& names_;
  std::int64_t max_rows_;
  bool header_ = true;
  std::vector<std::string> header_names_;
  std::vector<Signal*> wanted_;  // per column: the signal it holds, or nullptr
  std::size_t field_ = 0;        // fields of the current row so far
  long line_ = 0, header_line_ = 0, line_rows_ = 0;
  std::optional<std::string> error_;
};

}  // namespace

Recording read_csv_recording(const std::string& path, const SignalNames& names,
                             const CsvOptions& options) {
  std::istringstream in;
  try {
    in.str(read_regular_file(path, kMaxRecordingBytes));  // regular_file.hpp
  } catch (const FileError& e) {
    throw ImportError(e.what());
  }
  Recording rec;
  rec.file = path;
  rec.kind = "column";
  CsvTable table(rec, names, options.max_rows);
  csv_parser parser;
  if (csv_init(&parser, CSV_STRICT | CSV_STRICT_FINI | CSV_APPEND_NULL) != 0)
    throw ImportError(fmt::format("{}: cannot set up the CSV parser", path));
  csv_set_delim(&parser, static_cast<unsigned char>(options.delimiter));
  // One line at a time, so that a row's end is known to be on the line just fed (libcsv skips
  // empty lines and keeps quoted newlines inside a field).
  std::string line;
  long number = 0;
  std::string parse_error;
  while (!table.error() && std::getline(in, line)) {
    table.set_line(++number);
    if (!in.eof()) line.push_back('\n');
    if (csv_parse(&parser, line.data(), line.size(), CsvTable::on_field, CsvTable::on_row,
                  &table) != line.size()) {
      parse_error = fmt::format("{}: line {}: {}", path, number, csv_strerror(csv_error(&parser)));
      break;
    }
  }
  if (parse_error.empty() && !table.error() &&
      csv_fini(&parser, CsvTable::on_field, CsvTable::on_row, &table) != 0)
    parse_error = fmt::format("{}: line {}: {} (an unterminated quoted field?)", path, number,
                              csv_strerror(csv_error(&parser)));
  csv_free(&parser);
  if (!parse_error.empty()) throw ImportError(parse_error);
  if (table.error()) throw ImportError(*table.error());
  if (!table.header_seen()) throw ImportError(fmt::format("{}: the file is empty", path));
  if (rec.lines.empty()) throw ImportError(fmt::format("{}: no data rows after the header", path));
  return rec;
}

}  // namespace ffrig::import
