#include "ffrig/mimo_guard.hpp"

#include <fmt/format.h>

#include "ffrig/feedforward_guard.hpp"

namespace ffrig {
namespace {

// check_update names the one-axis key "[limits] min_step[i]" (i into the axis's parameters);
// a multi-axis stage's floor is its entry's own min_step.
std::string entry_key(std::string reason, const CffStructure& cff,
                      const std::vector<Eigen::Index>& which) {
  const std::string key = "[limits] min_step[";
  const std::size_t at = reason.find(key);
  if (at == std::string::npos) return reason;
  const std::size_t end = reason.find(']', at + key.size());
  const std::size_t i = std::stoul(reason.substr(at + key.size(), end - at - key.size()));
  if (i >= which.size()) return reason;
  const auto p = static_cast<std::size_t>(which[i]);
  for (std::size_t e = 0; e < cff.entries().size(); ++e)
    if (p >= cff.offset(e) && p < cff.offset(e) + cff.entries()[e].basis.size())
      return reason.substr(0, at) +
             fmt::format("min_step[{}] of its [[feedforward]] entry", p - cff.offset(e)) +
             reason.substr(end + 1);
  return reason;
}

}  // namespace

std::vector<Eigen::Index> axis_parameters(const CffStructure& cff, std::size_t axis) {
  std::vector<Eigen::Index> out;
  for (std::size_t e = 0; e < cff.entries().size(); ++e) {
    if (cff.entries()[e].row != axis) continue;
    const auto at = static_cast<Eigen::Index>(cff.offset(e));
    for (std::size_t i = 0; i < cff.entries()[e].basis.size(); ++i)
      out.push_back(at + static_cast<Eigen::Index>(i));
  }
  return out;
}

Eigen::VectorXd select(const Eigen::VectorXd& v, const std::vector<Eigen::Index>& which) {
  if (v.size() == 0) return v;
  Eigen::VectorXd out(static_cast<Eigen::Index>(which.size()));
  for (std::size_t i = 0; i < which.size(); ++i) out[static_cast<Eigen::Index>(i)] = v[which[i]];
  return out;
}

UpdateLimits select_limits(const UpdateLimits& limits, const std::vector<Eigen::Index>& which) {
  UpdateLimits out = limits;
  out.lower = select(limits.lower, which);
  out.upper = select(limits.upper, which);
  out.min_step = select(limits.min_step, which);
  out.sign.clear();
  if (!limits.sign.empty())
    for (Eigen::Index i : which) out.sign.push_back(limits.sign[static_cast<std::size_t>(i)]);
  return out;
}

UpdateDecision check_axis_update(const CffStructure& cff, std::size_t axis,
                                 const UpdateLimits& row_limits, const Eigen::VectorXd& current,
                                 const Eigen::VectorXd& proposed,
                                 const std::vector<std::string>& row_names,
                                 const Eigen::VectorXd& std) {
  UpdateDecision d = check_update(row_limits, current, proposed, row_names, std);
  d.reason = entry_key(std::move(d.reason), cff, axis_parameters(cff, axis));
  // A rational entry of the row whose A(theta) has a root on or outside the unit circle is never
  // applied (feedforward_guard.hpp), and with it the axis's update.
  std::size_t in_row = 0;  // the entry's first parameter in the row's order (axis_parameters)
  for (std::size_t e = 0; e < cff.entries().size(); ++e) {
    const CffEntry& entry = cff.entries()[e];
    if (entry.row != axis) continue;
    const std::size_t at = in_row;
    in_row += entry.basis.size();
    if (!d.accepted || !entry.basis.rational()) continue;
    const std::string unstable = unstable_feedforward(
        entry.basis, proposed.segment(static_cast<Eigen::Index>(at),
                                      static_cast<Eigen::Index>(entry.basis.size())));
    if (unstable.empty()) continue;
    if (cff.axes() == 1) {
      d = {false, unstable};
      continue;
    }
    // row_names[...] is "<function>[<drive>,<reference>]" (CffStructure::names).
    const std::string& first = row_names.at(at);
    const std::size_t open = first.find('['), comma = first.find(',', open);
    const std::string entry_label = open == std::string::npos ? first : first.substr(open);
    const std::string drive = comma == std::string::npos ? std::to_string(axis)
                                                         : first.substr(open + 1, comma - open - 1);
    d = {false, fmt::format("axis {}, Cff entry {}: {}", drive, entry_label, unstable)};
  }
  return d;
}

std::vector<UpdateDecision> check_mimo_update(const CffStructure& cff, const UpdateLimits& limits,
                                              const Eigen::VectorXd& current,
                                              const Eigen::VectorXd& proposed,
                                              const std::vector<std::string>& names,
                                              const Eigen::VectorXd& std) {
  std::vector<UpdateDecision> out;
  for (std::size_t a = 0; a < cff.axes(); ++a) {
    const std::vector<Eigen::Index> which = axis_parameters(cff, a);
    if (which.empty()) {
      out.push_back({true, ""});
      continue;
    }
    std::vector<std::string> axis_names;
    for (Eigen::Index i : which) axis_names.push_back(names[static_cast<std::size_t>(i)]);
    out.push_back(check_axis_update(cff, a, select_limits(limits, which), select(current, which),
                                    select(proposed, which), axis_names, select(std, which)));
  }
  return out;
}

Eigen::VectorXd apply_axis_decisions(const CffStructure& cff, const Eigen::VectorXd& current,
                                     const Eigen::VectorXd& proposed,
                                     const std::vector<UpdateDecision>& decisions) {
  Eigen::VectorXd out = current;
  for (std::size_t a = 0; a < cff.axes() && a < decisions.size(); ++a)
    if (decisions[a].accepted)
      for (Eigen::Index i : axis_parameters(cff, a)) out[i] = proposed[i];
  canonicalize_zeros(out);
  return out;
}

}  // namespace ffrig
