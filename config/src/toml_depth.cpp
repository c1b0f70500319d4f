#include "ffrig/toml_depth.hpp"

#include <fmt/format.h>

#include <vector>

namespace ffrig {
namespace {

/// One pass over the text. A container (the top level under its table header, an array, an
/// inline table) sits at a depth; a key in it adds its segments, a value that opens an array or
/// inline table one more. The open containers' depths are kept on a stack, bounded by the limit.
class DepthScan {
 public:
  DepthScan(const std::string& text, std::size_t max_depth) : t_(text), max_(max_depth) {}

  /// The line (1-based) where the text first goes deeper than max_depth, or 0.
  std::size_t run() {
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (c == '\n') {
        ++line_;
        ++i_;
        // A new line at the top level starts a key (or a header); inside an array it does not.
        if (open_.empty()) start_key();
        continue;
      }
      if (c == '#') {
        while (i_ < t_.size() && t_[i_] != '\n') ++i_;
        continue;
      }
      if (c == '"' || c == '\'') {
        skip_string();
        continue;
      }
      if (in_key_ && open_.empty() && c == '[' && !key_started_) {
        if (header()) return line_;
        continue;
      }
      ++i_;
      if (c == ' ' || c == '\t' || c == '\r') continue;
      if (in_key_) {
        if (c == '=') {
          in_key_ = false;
        } else if (c == '.') {
          ++key_segments_;
          if (value_depth() > max_) return line_;
        } else {
          key_started_ = true;
        }
        continue;
      }
      if (c == '[' || c == '{') {
        const std::size_t depth = value_depth() + 1;
        if (depth > max_) return line_;  // before the stack grows further
        open_.push_back({depth, c == '{'});
        if (c == '{') start_key();
      } else if ((c == ']' || c == '}') && !open_.empty()) {
        open_.pop_back();
        in_key_ = false;
      } else if (c == ',' && !open_.empty() && open_.back().inline_table) {
        start_key();
      }
    }
    return 0;
  }

 private:
  struct Container {
    std::size_t depth;
    bool inline_table;  // else an array
  };

  /// The depth of the value being read: an array's element sits at the array's depth; a key's
  /// value (top level, inline table) at its container's depth plus the key's segments.
  std::size_t value_depth() const {
    if (open_.empty()) return header_segments_ + key_segments_;
    return open_.back().depth + (open_.back().inline_table ? key_segments_ : 0);
  }

  void start_key() {
    in_key_ = true;
    key_started_ = false;
    key_segments_ = 1;
  }

  /// `[a.b]` or `[[a.b]]`: its segments are the depth of the keys under it. True if too deep.
  bool header() {
    header_segments_ = 1;
    ++i_;
    while (i_ < t_.size() && t_[i_] != ']' && t_[i_] != '\n') {
      const char c = t_[i_];
      if (c == '"' || c == '\'') {
        skip_string();
        continue;
      }
      ++i_;
      if (c == '.' && ++header_segments_ > max_) return true;
    }
    while (i_ < t_.size() && t_[i_] == ']') ++i_;
    in_key_ = false;  // what follows on the line is a comment or an error for the parser
    return false;
  }

  /// Past a basic, literal or multi-line string (its newlines counted); an unterminated one
  /// ends at the end of the text (or line), for the parser to name.
  void skip_string() {
    const char q = t_[i_];
    key_started_ = true;
    if (t_.compare(i_, 3, std::string(3, q)) == 0) {
      i_ += 3;
      while (i_ < t_.size()) {
        if (q == '"' && t_[i_] == '\\') {
          if (i_ + 1 < t_.size() && t_[i_ + 1] == '\n') ++line_;
          i_ += 2;
          continue;
        }
        if (t_.compare(i_, 3, std::string(3, q)) == 0) {
          i_ += 3;
          // Up to two quotes right before the closing three belong to the string.
          for (int k = 0; k < 2 && i_ < t_.size() && t_[i_] == q; ++k) ++i_;
          return;
        }
        if (t_[i_] == '\n') ++line_;
        ++i_;
      }
      return;
    }
    ++i_;
    while (i_ < t_.size() && t_[i_] != '\n') {
      if (q == '"' && t_[i_] == '\\') {
        i_ += 2;
        continue;
      }
      if (t_[i_++] == q) return;
    }
  }

  const std::string& t_;
  std::size_t max_;
  std::size_t i_ = 0, line_ = 1;
  std::vector<Container> open_;      // the arrays and inline tables open here
  std::size_t header_segments_ = 0;  // of the last [table] header
  std::size_t key_segments_ = 1;
  bool in_key_ = true, key_started_ = false;
};

}  // namespace

std::string toml_depth_problem(const std::string& text, const std::string& source,
                               std::size_t max_depth) {
  const std::size_t line = DepthScan(text, max_depth).run();
  if (line == 0) return "";
  return fmt::format(
      "{}:{}: nested deeper than {} levels (table header and dotted key segments, arrays and "
      "inline tables); a config needs a few",
      source, line, max_depth);
}

}  // namespace ffrig
