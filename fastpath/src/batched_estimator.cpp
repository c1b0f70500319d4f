// The fast path of the estimator (batched_estimator.hpp): the reference's arithmetic, lanes side
// by side. Every helper of an FFRIG_TARGET_CLONES function is inlined into it (the vzeroupper
// trap, target_clones.hpp).
#include "ffrig/batched_estimator.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <cstring>
#include <deque>
#include <utility>

#include "ffrig/covariance_lanes.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/filter_lanes.hpp"
#include "ffrig/fir_kernel.hpp"
#include "ffrig/model_set_analysis.hpp"
#include "ffrig/rational_batched.hpp"
#include "ffrig/request_validation.hpp"
#include "ffrig/residual_lanes.hpp"
#include "ffrig/sandwich_sums.hpp"
#include "target_clones.hpp"

namespace ffrig {

namespace {

// The sums over the samples run as 16 interleaved partial sums (sample k into partial k mod
// 16), held in two 8-wide vectors: the same lane-wise IEEE arithmetic (no contraction,
// -ffp-contract=off) whether a vector is an AVX-512 register or two AVX2 or four SSE2 ones, so
// the same bits on every CPU.
typedef double V8 __attribute__((vector_size(64)));
constexpr std::size_t kPartials = 16;

__attribute__((always_inline)) inline V8 load8(const double* p) {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The partial sums acc[0..1] plus the tail terms t[0..tail) (sample k of the tail into
// partial k), added pairwise: (p0 + p8) ..., then halves again.
__attribute__((always_inline)) inline double reduce(const V8* acc, const double* t,
                                                    std::size_t tail) {
  double s[kPartials];
  std::memcpy(s, acc, sizeof s);
  for (std::size_t j = 0; j < tail; ++j) s[j] += t[j];
  for (std::size_t w = kPartials / 2; w >= 1; w /= 2)
    for (std::size_t i = 0; i < w; ++i) s[i] += s[i + w];
  return s[0];
}

// Sums of a[p][k] b[p][k] for several pairs p in one pass over the samples, each with 16
// partial sums (four accumulators of four) reduced pairwise: a pair's bits do not depend on
// the other pairs. The columns of one solve (z, phi, e) are read once instead of once per
// product. At most kMaxPairs pairs.
constexpr std::size_t kMaxPairs = 16;
// P pairs at a time, unrolled so that the accumulators can stay in registers.
template <std::size_t P>
__attribute__((always_inline)) inline void dots_of(const double* const* a, const double* const* b,
                                                   std::size_t n, double* out) {
  V8 acc[P][2] = {};
  std::size_t k = 0;
  for (; k + kPartials <= n; k += kPartials)
#pragma GCC unroll 16
    for (std::size_t p = 0; p < P; ++p) {
      const double* x = a[p] + k;
      const double* y = b[p] + k;
      acc[p][0] += load8(x) * load8(y);
      acc[p][1] += load8(x + 8) * load8(y + 8);
    }
  const std::size_t tail = n - k;
  for (std::size_t p = 0; p < P; ++p) {
    double t[kPartials];
    for (std::size_t j = 0; j < tail; ++j) t[j] = a[p][k + j] * b[p][k + j];
    out[p] = reduce(acc[p], t, tail);
  }
}

FFRIG_TARGET_CLONES
void dots(const double* const* a, const double* const* b, std::size_t pairs, std::size_t n,
          double* out) {
  // Groups of up to four pairs: 16 accumulator vectors, what the registers hold.
  while (pairs > 0) {
    switch (pairs) {
      case 1:
        dots_of<1>(a, b, n, out);
        return;
      case 2:
        dots_of<2>(a, b, n, out);
        return;
      case 3:
        dots_of<3>(a, b, n, out);
        return;
      default:
        dots_of<4>(a, b, n, out);
        a += 4;
        b += 4;
        out += 4;
        pairs -= 4;
    }
  }
}

// Sum of (e[k] - sum_j phi_j[k] d[j])^2.
FFRIG_TARGET_CLONES
double residual_squares(const double* e, const double* const* phi, const double* d, int nt,
                        std::size_t n) {
  V8 a0 = {}, a1 = {};
  std::size_t k = 0;
  for (; k + kPartials <= n; k += kPartials) {
    V8 r0 = load8(e + k), r1 = load8(e + k + 8);
    for (int i = 0; i < nt; ++i) {
      const double* p = phi[i] + k;
      r0 -= load8(p) * d[i];
      r1 -= load8(p + 8) * d[i];
    }
    a0 += r0 * r0;
    a1 += r1 * r1;
  }
  const V8 acc[2] = {a0, a1};
  double t[kPartials];
  const std::size_t tail = n - k;
  for (std::size_t j = 0; j < tail; ++j) {
    double r = e[k + j];
    for (int i = 0; i < nt; ++i) r -= phi[i][k + j] * d[i];
    t[j] = r * r;
  }
  return reduce(acc, t, tail);
}

// 0 if every v[k] is finite, else NaN: v * 0 is NaN exactly for NaN and +-Inf.
FFRIG_TARGET_CLONES
double finite_probe(const double* v, std::size_t n) {
  V8 a0 = {}, a1 = {};
  std::size_t k = 0;
  for (; k + 16 <= n; k += 16) {
    a0 += load8(v + k) * 0.0;
    a1 += load8(v + k + 8) * 0.0;
  }
  const V8 acc = a0 + a1;
  double s = 0.0;
  for (int i = 0; i < 8; ++i) s += acc[i];
  for (; k < n; ++k) s += v[k] * 0.0;
  return s;
}

// out[k] = x[n - 1 - k], eight samples a vector (a copy: any width, the same bits).
FFRIG_TARGET_CLONES
void reversed_copy(const double* x, std::size_t n, double* out) {
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const V8 w = load8(x + n - 8 - k);
    // The lanes reversed: GCC's generic shuffle; clang (the sanitizer builds) spells it with the
    // indices as arguments.
#if defined(__clang__)
    const V8 v = __builtin_shufflevector(w, w, 7, 6, 5, 4, 3, 2, 1, 0);
#else
    typedef long long I8 __attribute__((vector_size(64)));
    const V8 v = __builtin_shuffle(w, I8{7, 6, 5, 4, 3, 2, 1, 0});
#endif
    std::memcpy(out + k, &v, sizeof v);
  }
  for (; k < n; ++k) out[k] = x[n - 1 - k];
}

bool all_finite(const double* v, std::size_t n) { return finite_probe(v, n) == 0.0; }
// For a request whose data the caller has already seen finite (UpdateRequest::finite).
bool seen_finite(const double*, std::size_t) { return true; }

// solve_iv on columns given by pointers (n samples each): no copies of the N-row data.
bool is_stable(const KnownSums& k, const double* a, const double* b) {
  bool sa = false, sb = false;
  for (const double* p : k.stable) {
    sa = sa || p == a;
    sb = sb || p == b;
  }
  return sa && sb;
}

// The sum of pair (a, b) if `k` holds it.
const double* known_sum(const KnownSums& k, const double* a, const double* b) {
  for (std::size_t i = 0; i < k.sum.size(); ++i)
    if (k.a[i] == a && k.b[i] == b) return &k.sum[i];
  return nullptr;
}

// solve_iv on columns given by pointers (n samples each): no copies of the N-row data. The
// sums of pairs of `known[i]`'s stable columns come from it (and are kept there once formed).
IvSolution solve_columns(const double* const* z, Eigen::Index nz, const double* const* phi,
                         Eigen::Index nt, const double* e, std::size_t n,
                         const Eigen::MatrixXd& weighting, double max_condition_number,
                         const std::vector<std::string>& names, KnownSums* const* known,
                         std::size_t nknown) {
  if (nz < nt) throw ConfigError(fmt::format("n_z = {} must be >= n_theta = {}", nz, nt));
  // The sums of eq. (4) straight from the columns (no scaled copies of the N-row matrices);
  // scaling to unit RMS is applied to the small matrices afterwards, which is the same thing.
  // The sums go straight into the IvSums the solve reads (no copies), and the index vectors
  // below are this thread's scratch: a solve allocates nothing for them once they have grown.
  thread_local IvSums out;
  out.zz.resize(nz, nz);
  out.zphi.resize(nz, nt);
  out.ze.resize(nz);
  out.phiphi.resize(nt);
  // Every product of two columns, each taken once (z = phi for `ls`: a b and b a have the same
  // bits), all in one pass (dots); then the matrices are filled from them.
  thread_local std::vector<std::pair<const double*, const double*>> pairs;
  thread_local std::vector<std::size_t> j_slot, r_slot, e_slot, p_slot, todo;
  thread_local std::vector<double> sums;
  pairs.clear();
  auto slot = [&](const double* a, const double* b) {
    if (b < a) std::swap(a, b);
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (pairs[i].first == a && pairs[i].second == b) return i;
    pairs.emplace_back(a, b);
    return pairs.size() - 1;
  };
  j_slot.resize(static_cast<std::size_t>(nz * nz));
  r_slot.resize(static_cast<std::size_t>(nz * nt));
  e_slot.resize(static_cast<std::size_t>(nz));
  p_slot.resize(static_cast<std::size_t>(nt));
  for (Eigen::Index i = 0; i < nz; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j)
      j_slot[static_cast<std::size_t>(i * nz + j)] = slot(z[i], z[j]);
    for (Eigen::Index j = 0; j < nt; ++j)
      r_slot[static_cast<std::size_t>(i * nt + j)] = slot(z[i], phi[j]);
    e_slot[static_cast<std::size_t>(i)] = slot(z[i], e);
  }
  for (Eigen::Index j = 0; j < nt; ++j) p_slot[static_cast<std::size_t>(j)] = slot(phi[j], phi[j]);
  sums.resize(pairs.size());
  todo.clear();  // the pairs no `known` holds
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const double* found = nullptr;
    for (std::size_t q = 0; q < nknown && !found; ++q)
      found = known_sum(*known[q], pairs[i].first, pairs[i].second);
    if (found)
      sums[i] = *found;
    else
      todo.push_back(i);
  }
  for (std::size_t first = 0; first < todo.size(); first += kMaxPairs) {
    const std::size_t count = std::min(kMaxPairs, todo.size() - first);
    const double* as[kMaxPairs];
    const double* bs[kMaxPairs];
    double formed[kMaxPairs];
    for (std::size_t i = 0; i < count; ++i) {
      as[i] = pairs[todo[first + i]].first;
      bs[i] = pairs[todo[first + i]].second;
    }
    dots(as, bs, count, n, formed);
    for (std::size_t i = 0; i < count; ++i) {
      sums[todo[first + i]] = formed[i];
      for (std::size_t q = 0; q < nknown; ++q)
        if (is_stable(*known[q], as[i], bs[i])) {
          known[q]->a.push_back(as[i]);
          known[q]->b.push_back(bs[i]);
          known[q]->sum.push_back(formed[i]);
          break;
        }
    }
  }
  for (Eigen::Index i = 0; i < nz; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j)
      out.zz(i, j) = out.zz(j, i) = sums[j_slot[static_cast<std::size_t>(i * nz + j)]];
    for (Eigen::Index j = 0; j < nt; ++j)
      out.zphi(i, j) = sums[r_slot[static_cast<std::size_t>(i * nt + j)]];
    out.ze[i] = sums[e_slot[static_cast<std::size_t>(i)]];
  }
  for (Eigen::Index j = 0; j < nt; ++j) out.phiphi[j] = sums[p_slot[static_cast<std::size_t>(j)]];
  // e - phi delta, one pass, no N-row temporary. One pointer captured: the std::function holds
  // it in place, without allocating.
  const struct {
    const double* e;
    const double* const* phi;
    int nt;
    std::size_t n;
  } residual{e, phi, static_cast<int>(nt), n};
  const auto* r = &residual;
  return solve_iv_from_sums(out, n, weighting, max_condition_number, names,
                            [r](const Eigen::VectorXd& delta) {
                              return residual_squares(r->e, r->phi, delta.data(), r->nt, r->n);
                            });
}

// The columns of m as pointers, into c (which keeps its capacity).
void columns_into(const Eigen::MatrixXd& m, std::vector<const double*>& c) {
  c.resize(static_cast<std::size_t>(m.cols()));
  for (Eigen::Index i = 0; i < m.cols(); ++i) c[static_cast<std::size_t>(i)] = m.col(i).data();
}

}  // namespace

void append_model_key(const LoopModel& model, std::vector<double>& key) {
  // Sizes before coefficients, so that different splits of the same numbers cannot collide.
  auto add = [&](const Polynomial& p) {
    key.push_back(static_cast<double>(p.size()));
    key.insert(key.end(), p.coefficients().begin(), p.coefficients().end());
  };
  add(model.feedback.num());
  add(model.feedback.den());
  key.push_back(static_cast<double>(model.basis.size()));
  for (const auto& f : model.basis.functions()) add(f.psi);
  for (const auto& f : model.basis.denominator()) add(f.psi);  // none for a polynomial basis
  key.push_back(model.true_plant ? 1.0 : 0.0);
  if (model.true_plant) {
    add(model.true_plant->num());
    add(model.true_plant->den());
  }
}

std::vector<double> estimation_key(const LoopModel& model, const EstimatorConfig& config) {
  std::vector<double> key;
  append_model_key(model, key);
  key.push_back(static_cast<double>(config.method.row()));
  const Polynomial* prefilter[] = {&config.prefilter.num(), &config.prefilter.den()};
  for (const Polynomial* p : prefilter) {
    key.push_back(static_cast<double>(p->size()));
    key.insert(key.end(), p->coefficients().begin(), p->coefficients().end());
  }
  key.push_back(static_cast<double>(config.weighting.size()));
  key.insert(key.end(), config.weighting.data(), config.weighting.data() + config.weighting.size());
  key.push_back(config.instrument_lags);
  key.push_back(config.bootstrap_tolerance);
  key.push_back(config.bootstrap_max_steps);
  key.push_back(config.max_condition_number);
  key.push_back(static_cast<double>(config.noise_model));
  for (const Polynomial* p : {&config.noise_filter.num(), &config.noise_filter.den()}) {
    key.push_back(static_cast<double>(p->size()));
    key.insert(key.end(), p->coefficients().begin(), p->coefficients().end());
  }
  return key;
}

struct EstimatorCacheAccess {
  using Entry = EstimatorCache::Entry;
  static bool same(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  }
  // Entry e holds the reference r (of UpdateRequest::shared_r_id id, 0: none): by the id when
  // both have one (the loop's reference never changes), else sample by sample.
  static bool holds(const Entry& e, const std::vector<double>& r, std::uint64_t id) {
    if (id != 0 && e.r_id == id) return true;
    return same(e.r, r);
  }
  // Brings the cache up to date for the model and the references r[i] (nullptr: no lane) of
  // shared_r_id id[i]; entry[i] is the index of lane i's entry. Entries no lane uses are dropped.
  static void refresh(EstimatorCache& c, const LoopModel& model,
                      const std::vector<const std::vector<double>*>& r,
                      const std::vector<std::uint64_t>& id, std::vector<std::size_t>& entry) {
    c.scratch_.clear();
    append_model_key(model, c.scratch_);
    if (!same(c.scratch_, c.key_)) {
      c.entries_.clear();
      std::swap(c.key_, c.scratch_);
    }
    std::vector<Entry> next;
    entry.assign(r.size(), 0);
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!r[i]) continue;
      bool found = false;
      for (std::size_t j = 0; j < i && !found; ++j)  // the same vector as an earlier lane
        if (r[j] == r[i]) entry[i] = entry[j], found = true;
      for (std::size_t j = 0; j < next.size() && !found; ++j)
        if (holds(next[j], *r[i], id[i])) entry[i] = j, found = true;
      for (auto it = c.entries_.begin(); it != c.entries_.end() && !found; ++it)
        if (holds(*it, *r[i], id[i])) {
          entry[i] = next.size();
          next.push_back(std::move(*it));
          c.entries_.erase(it);
          found = true;
        }
      if (found) continue;
      Entry e;
      e.r = *r[i];
      e.r_id = id[i];
      e.psi_r = basis_applied(model.basis, e.r);
      e.psi_r_rms = column_rms(e.psi_r);
      entry[i] = next.size();
      next.push_back(std::move(e));
    }
    c.entries_ = std::move(next);
  }
  static const Entry& get(const EstimatorCache& c, std::size_t i) { return c.entries_[i]; }
  static Entry& mutable_entry(EstimatorCache& c, std::size_t i) { return c.entries_[i]; }
  static const Eigen::MatrixXd& optimal(EstimatorCache& c, std::size_t i, const LoopModel& model) {
    Entry& e = c.entries_[i];
    if (e.optimal.rows() == 0)
      e.optimal = basis_filtered(model.basis, process_sensitivity(model), e.r);
    return e.optimal;
  }
};

namespace {

// How the fast path forms z of the instruments it has a kernel for; every other row of the
// table (a new instrument) is formed by its own function, lane by lane (`kTableFunction`).
enum class Kernel {
  kTableFunction,
  kRegressor,       // z = L phi^j itself
  kPsiR,            // z = Psi r, cached per reference
  kPsiSPR,          // z = Psi S P r, cached per reference
  kLoopFilteredR,   // z = Psi (Cfb + Cff(theta))^-1 r, theta bootstrapped; g r beside g y
  kLoopFilteredY2,  // z = Psi (Cfb + Cff^j)^-1 y of the second task; g y2 beside g y
};

Kernel kernel_of(Method method) {
  static constexpr std::pair<Method, Kernel> kKernels[] = {
      {Method::kLeastSquares, Kernel::kRegressor},
      {Method::kMethod1, Kernel::kPsiR},
      {Method::kMethod2, Kernel::kLoopFilteredY2},
      {Method::kProposed, Kernel::kLoopFilteredR},
      {Method::kOptimal, Kernel::kPsiSPR}};
  for (const auto& [m, kernel] : kKernels)
    if (m == method) return kernel;
  return Kernel::kTableFunction;
}

// The working state of one request of estimate_updates.
struct Lane {
  std::size_t index = 0;  // into requests / out
  const TaskData* task = nullptr;
  const TaskData* second = nullptr;
  bool live = false;           // no error so far and not finished
  std::size_t entry = 0;       // the cache entry of its reference
  TransferFunction g;          // (Cfb + Cff(theta^j))^-1, then the bootstrap's filter
  TransferFunction g_task;     // (Cfb + Cff(theta^j))^-1, for the residual filter h
  std::vector<double> fy, fz;  // g y and g (r or second y)
  Eigen::MatrixXd phi, raw, z;
  Eigen::VectorXd e;  // L e (only with a prefilter)
  const double* e_data = nullptr;
  const Eigen::MatrixXd* z_used = nullptr;  // the instrument of the last solve
  // The residual filter h's passes: [0] the unit impulse, [1 + c] column c of z reversed; in:
  // L x, out: g L x, then h x.
  std::vector<std::vector<double>> h_in, h_out;
  std::vector<const std::vector<double>*> h_src;  // L x: h_in[c], or the shared unit impulse
  Eigen::MatrixXd psi_b, reversed_filtered, gram;
  std::vector<double> impulse;
  NoiseColour colour;  // of the model set's output error (model_set_analysis.hpp)
  KnownSums known;     // of phi's columns and e
  IvSolution s;
  Update u;
  double change = INFINITY;
};

// The unit impulse of n samples (1, 0, 0, ...), or reversed in time (..., 0, 0, 1), one per
// length in `kept`.
const std::vector<double>& unit_impulse(std::deque<std::vector<double>>& kept, std::size_t n,
                                        bool reversed) {
  for (const std::vector<double>& v : kept)
    if (v.size() == n) return v;
  std::vector<double>& v = kept.emplace_back(n, 0.0);
  if (n > 0) v[reversed ? n - 1 : 0] = 1.0;
  return v;
}

template <typename F>
void guarded(Lane& lane, UpdateAttempt* out, F&& f) {
  if (!lane.live) return;
  try {
    f();
  } catch (const std::bad_alloc&) {
    throw;
  } catch (...) {
    out[lane.index].error = std::current_exception();
    lane.live = false;
  }
}

}  // namespace

void estimate_updates(const LoopModel& model, const EstimatorConfig& config,
                      const UpdateRequest* requests, std::size_t count, EstimatorCache& cache,
                      UpdateAttempt* out) {
  // Cff = B/A has its own lanes (rational_batched.hpp); everything below is the polynomial's.
  if (model.basis.rational()) return estimate_rational_updates(model, config, requests, count, out);
  const std::size_t nt = model.basis.size();
  const std::vector<std::string> names = model.basis.names();
  // The instrument is used as built (no delayed copies): L acts on phi and e only.
  const bool plain = config.instrument_lags == 0;
  const Method method = config.method;
  const Instrument& ins = instrument(method);
  const Kernel kernel = kernel_of(method);

  thread_local std::vector<Lane> lanes;  // scratch: buffers are reused from call to call
  if (lanes.size() < count) lanes.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = UpdateAttempt{};
    Lane& l = lanes[i];
    l.index = i;
    l.task = requests[i].task;
    l.second = requests[i].second;
    l.live = true;
    l.change = INFINITY;
  }

  // Validation, one lane at a time.
  // The per-call vectors below are this thread's (like `lanes`): cleared, not reallocated.
  thread_local std::vector<const std::vector<double>*> refs;
  thread_local std::vector<std::uint64_t> ref_ids;
  refs.assign(count, nullptr);
  ref_ids.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    guarded(l, out, [&] {
      // With the loop's reference in both tasks (shared_r_id) their r are known equal.
      const bool same_r = requests[i].shared_r && requests[i].shared_r_id != 0;
      validate_request(ins, l.task, l.second, nt, requests[i].finite ? seen_finite : all_finite,
                       same_r ? ReferenceCheck::kKnownEqual : ReferenceCheck::kCompare);
      const TaskData& task = *l.task;
      refs[i] = requests[i].shared_r ? requests[i].shared_r : &task.r;
      ref_ids[i] = same_r ? requests[i].shared_r_id : 0;
    });
  }

  // The reference must excite every basis function, whatever the instrument.
  thread_local std::vector<std::size_t> entry;
  EstimatorCacheAccess::refresh(cache, model, refs, ref_ids, entry);
  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    guarded(l, out, [&] {
      l.entry = entry[i];
      require_excitation(names, EstimatorCacheAccess::get(cache, l.entry).psi_r_rms, l.task->task);
      l.g = inverse_loop_filter(model, l.task->theta);
      l.g_task = l.g;
    });
  }

  // Every filter pass through g(theta^j) of every lane side by side: g y for phi, and g r for
  // `prop`'s first instrument or g y2 for `m2`'s.
  thread_local std::vector<const TransferFunction*> jg;
  thread_local std::vector<const std::vector<double>*> jx;
  thread_local std::vector<std::vector<double>*> jout;
  jg.clear();
  jx.clear();
  jout.clear();
  auto add_job = [&](const TransferFunction& g, const std::vector<double>& x,
                     std::vector<double>& y) {
    jg.push_back(&g);
    jx.push_back(&x);
    jout.push_back(&y);
  };
  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    if (!l.live) continue;
    add_job(l.g, l.task->y, l.fy);
    if (kernel == Kernel::kLoopFilteredR) add_job(l.g, l.task->r, l.fz);
    if (kernel == Kernel::kLoopFilteredY2) add_job(l.g, l.second->y, l.fz);
  }
  filter_signals_delta(jg.data(), jx.data(), jout.data(), jg.size());

  auto lagged_z = [&](Lane& l) -> const Eigen::MatrixXd& {
    if (plain) return l.raw;
    l.z = with_lags(l.raw, config.instrument_lags);
    return l.z;
  };
  // entry_sums: the sums of z's columns kept in the cache entry z belongs to (or nullptr).
  auto solve = [&](Lane& l, const Eigen::MatrixXd& z, KnownSums* entry_sums = nullptr) {
    l.z_used = &z;
    thread_local std::vector<const double*> zc, pc;
    columns_into(z, zc);
    columns_into(l.phi, pc);
    if (entry_sums && entry_sums->stable != zc) {  // new, or its matrix has moved
      entry_sums->reset();
      entry_sums->stable = zc;
    }
    KnownSums* known[] = {&l.known, entry_sums};
    return solve_columns(zc.data(), z.cols(), pc.data(), l.phi.cols(), l.e_data, l.task->samples(),
                         config.weighting, config.max_condition_number, names, known,
                         entry_sums ? 2 : 1);
  };

  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    guarded(l, out, [&] {
      const TaskData& task = *l.task;
      basis_applied_fast_into(model.basis, l.fy.data(), l.fy.size(), l.phi);
      if (!is_identity(config.prefilter)) {
        l.phi = prefiltered(config.prefilter, std::move(l.phi));
        l.e = prefiltered(config.prefilter,
                          Eigen::Map<const Eigen::VectorXd>(
                              task.e.data(), static_cast<Eigen::Index>(task.e.size())));
        l.e_data = l.e.data();
      } else {
        l.e_data = task.e.data();
      }
      // phi and e stay as they are through this lane's solves (the bootstrap's steps).
      l.known.reset();
      columns_into(l.phi, l.known.stable);
      l.known.stable.push_back(l.e_data);
      Update& u = l.u;
      u = Update{};
      u.method = method;
      u.task = task.task;
      u.theta_prev = task.theta;
      u.samples = static_cast<long>(task.samples());
      u.bootstrap_steps = 1;
      if (ins.tasks == 2) u.second_task = l.second->task;
      u.bootstrap_converged = !ins.bootstrapped;
      // The fast kernels of the table's instruments; any other is formed by its function.
      if (kernel == Kernel::kRegressor) {
        if (config.instrument_lags == 0) {
          l.s = solve(l, l.phi);
        } else {
          l.z = with_lags(l.phi, config.instrument_lags);
          l.s = solve(l, l.z);
        }
      } else if (kernel == Kernel::kPsiR && plain) {
        l.s = solve(l, EstimatorCacheAccess::get(cache, l.entry).psi_r,
                    &EstimatorCacheAccess::mutable_entry(cache, l.entry).psi_r_sums);
      } else if (kernel == Kernel::kPsiR) {
        l.raw = EstimatorCacheAccess::get(cache, l.entry).psi_r;
        l.s = solve(l, lagged_z(l));
      } else if (kernel == Kernel::kPsiSPR && plain) {
        const Eigen::MatrixXd& z = EstimatorCacheAccess::optimal(cache, l.entry, model);
        l.s = solve(l, z, &EstimatorCacheAccess::mutable_entry(cache, l.entry).optimal_sums);
      } else if (kernel == Kernel::kPsiSPR) {
        l.raw = EstimatorCacheAccess::optimal(cache, l.entry, model);
        l.s = solve(l, lagged_z(l));
      } else if (kernel == Kernel::kLoopFilteredY2 || kernel == Kernel::kLoopFilteredR) {
        // Psi g y2, or Sect. V-B's Step 1-2 with the instrument at theta^j (Step 3-4 below).
        basis_applied_fast_into(model.basis, l.fz.data(), l.fz.size(), l.raw);
        l.s = solve(l, lagged_z(l));
      } else {
        l.raw = ins.form({model, task, l.second, l.phi, task.theta});
        l.s = solve(l, lagged_z(l));
      }
    });
  }

  // `prop`, Step 3-4: the instrument at theta^j + theta^Delta until theta^Delta settles. Each
  // round filters r of the lanes still running side by side; a lane that settles (or errs)
  // drops out, so it stops after exactly the steps it takes alone.
  if (ins.bootstrapped) {
    thread_local std::vector<Lane*> running;
    running.clear();
    for (std::size_t i = 0; i < count; ++i)
      if (lanes[i].live) running.push_back(&lanes[i]);
    while (!running.empty()) {
      jg.clear();
      jx.clear();
      jout.clear();
      thread_local std::vector<Lane*> stepping;
      stepping.clear();
      for (Lane* l : running) {
        if (l->u.bootstrap_steps >= config.bootstrap_max_steps) continue;  // capped: done
        guarded(*l, out, [&] {
          const Eigen::VectorXd theta_b = l->task->theta + l->s.delta;
          if (kernel == Kernel::kLoopFilteredR) {
            l->g = inverse_loop_filter(model, theta_b);
            add_job(l->g, l->task->r, l->fz);
          } else {
            l->raw = ins.form({model, *l->task, l->second, l->phi, theta_b});
          }
          stepping.push_back(l);
        });
      }
      filter_signals_delta(jg.data(), jx.data(), jout.data(), jg.size());
      running.clear();
      for (Lane* l : stepping) {
        guarded(*l, out, [&] {
          if (kernel == Kernel::kLoopFilteredR)
            basis_applied_fast_into(model.basis, l->fz.data(), l->fz.size(), l->raw);
          IvSolution next = solve(*l, lagged_z(*l));
          ++l->u.bootstrap_steps;
          const double change = bootstrap_change(l->task->theta, l->s.delta, next.delta,
                                                 next.covariance.diagonal().cwiseSqrt());
          l->change = change;
          l->s = std::move(next);
          if (change <= config.bootstrap_tolerance)
            l->u.bootstrap_converged = true;
          else
            running.push_back(l);
        });
      }
    }
  }

  // The covariance for the residual filter h = L (1 + Psi delta g_task) of each lane (see
  // estimator.hpp): h's impulse response and h on every instrument column reversed in time.
  // L first (extended precision, as for phi), then every lane's g passes side by side.
  const bool coloured = sensitivity_coloured(config.noise_model);
  const bool prefiltered_h =
      !is_identity(config.prefilter) || (coloured && !is_identity(config.noise_filter));
  // Without L and a stated colour, h x = x + Psi delta (g x) in one pass a signal, read
  // backwards from z's columns (residual_lanes.hpp): no reversed copies, no N-sample g x.
  const bool one_pass = !coloured && !prefiltered_h;
  // The unit impulses of the lengths met, kept from call to call (a deque: the jobs point into
  // it); a few lengths at most, renewed when more turn up. One pass reads its impulse reversed.
  thread_local std::deque<std::vector<double>> impulses_of_length, reversed_impulses;
  if (impulses_of_length.size() > 8) impulses_of_length.clear();
  if (reversed_impulses.size() > 8) reversed_impulses.clear();
  jg.clear();
  jx.clear();
  jout.clear();
  thread_local std::vector<ResidualJob> residual_jobs;
  residual_jobs.clear();
  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    guarded(l, out, [&] {
      const Eigen::MatrixXd& z = *l.z_used;
      const std::size_t n = l.task->samples();
      const auto nz = static_cast<std::size_t>(z.cols());
      if (one_pass) {
        l.reversed_filtered.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(nz));
        l.impulse.resize(n);
        const double* delta = l.s.delta.data();
        residual_jobs.push_back({&l.g_task, unit_impulse(reversed_impulses, n, true).data(), n,
                                 delta, l.impulse.data()});
        for (std::size_t c = 0; c < nz; ++c) {
          const auto col = static_cast<Eigen::Index>(c);
          residual_jobs.push_back(
              {&l.g_task, z.col(col).data(), n, delta, l.reversed_filtered.col(col).data()});
        }
        return;
      }
      l.h_in.resize(nz + 1);
      l.h_out.resize(nz + 1);
      l.h_src.resize(nz + 1);
      for (std::size_t c = 0; c <= nz; ++c) l.h_src[c] = &l.h_in[c];
      if (prefiltered_h) {  // L (and H) on the impulse of this lane
        l.h_in[0].assign(n, 0.0);
        l.h_in[0][0] = 1.0;
      } else {  // the impulse itself, one for every lane of this length
        l.h_in[0].clear();
        l.h_src[0] = &unit_impulse(impulses_of_length, n, false);
      }
      for (std::size_t c = 0; c < nz; ++c) {
        std::vector<double>& v = l.h_in[c + 1];
        v.resize(n);
        const double* col = z.col(static_cast<Eigen::Index>(c)).data();
        reversed_copy(col, n, v.data());
      }
      // L, and with white or coloured v stated H (the residual colour c = S H; estimator.hpp).
      for (const TransferFunction* filter : {&config.prefilter, &config.noise_filter}) {
        if (is_identity(*filter) || (filter == &config.noise_filter && !coloured)) continue;
        for (std::vector<double>& v : l.h_in) {
          if (v.empty()) continue;  // the shared impulse (no filter here)
          ExtendedFilter f(*filter);
          for (double& x : v) x = f.step(x);
        }
      }
      for (std::size_t c = 0; c <= nz; ++c) add_job(l.g_task, *l.h_src[c], l.h_out[c]);
    });
  }
  if (one_pass)
    residual_filters_reversed(model.basis, residual_jobs.data(), residual_jobs.size());
  else
    filter_signals_delta(jg.data(), jx.data(), jout.data(), jg.size());
  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    guarded(l, out, [&] {
      const std::size_t n = l.task->samples();
      const auto nz = static_cast<Eigen::Index>(l.z_used->cols());
      if (!one_pass) {
        l.reversed_filtered.resize(static_cast<Eigen::Index>(n), nz);
        const Eigen::VectorXd theta_next = l.task->theta + l.s.delta;
        l.impulse.resize(n);
        for (Eigen::Index c = 0; c <= nz; ++c) {
          // h x = L x + Psi delta (g L x), as residual_filter_applied computes it; with the
          // stated colour (h c) x = Psi theta_next (g H L x), as
          // coloured_residual_filter_applied.
          std::vector<double>& b = l.h_out[static_cast<std::size_t>(c)];
          const std::vector<double>& a = *l.h_src[static_cast<std::size_t>(c)];
          double* dst = c == 0 ? l.impulse.data() : l.reversed_filtered.col(c - 1).data();
          if (coloured) {
            basis_applied_fast_into(model.basis, b.data(), n, l.psi_b);
            Eigen::Map<Eigen::VectorXd>(dst, static_cast<Eigen::Index>(n)) = l.psi_b * theta_next;
          } else {  // a + Psi(b) delta without the N-row Psi(b)
            basis_combination_fast_into(model.basis, b.data(), n, a.data(), l.s.delta.data(), dst);
          }
        }
      }
      // The residual tests and the noise colour, as the reference does (model_set_analysis.hpp).
      l.colour = analyse_model_set(model, config, ins, *l.task, l.s.delta, *l.z_used, l.u);
      if (l.impulse.size() != n || l.s.gain.cols() != nz)  // the reference's error
        sandwich_covariance(l.s.gain, l.reversed_filtered, l.impulse, 0.0);
    });
  }
  // sandwich_covariance's two long sums of every lane side by side (covariance_lanes.hpp).
  thread_local std::vector<const std::vector<double>*> impulses;
  thread_local std::vector<const Eigen::MatrixXd*> filtered;
  thread_local std::vector<Eigen::MatrixXd*> grams;
  thread_local std::vector<Lane*> summed;
  impulses.clear();
  filtered.clear();
  grams.clear();
  summed.clear();
  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    if (!l.live) continue;
    impulses.push_back(&l.impulse);
    filtered.push_back(&l.reversed_filtered);
    grams.push_back(&l.gram);
    summed.push_back(&l);
  }
  thread_local std::vector<double> energies;
  energies.resize(summed.size());
  impulse_energies(impulses.data(), impulses.size(), energies.data());
  gram_matrices(filtered.data(), filtered.size(), grams.data());
  for (std::size_t j = 0; j < summed.size(); ++j) {
    Lane& l = *summed[j];
    guarded(l, out, [&] {
      const auto n = static_cast<double>(l.task->samples());
      double lambda2 = 0.0;
      const double residual_squares = l.s.residual_rms * l.s.residual_rms * n;
      l.s.covariance =
          sandwich_from_sums(l.s.gain, l.gram, residual_squares, energies[j], &lambda2);
      if (l.colour.order() > 0 && !coloured)
        l.s.covariance = coloured_sandwich(l.colour, l.s.gain, l.reversed_filtered);
      l.u.lambda_hat = std::sqrt(lambda2);
    });
  }

  for (std::size_t i = 0; i < count; ++i) {
    Lane& l = lanes[i];
    guarded(l, out, [&] {
      finish_update(l.u, *l.task, l.s, ins, config, l.change);
      Update& u = l.u;
      out[i].update = std::move(u);
    });
  }
}

Update estimate_update_fast(const LoopModel& model, const EstimatorConfig& config,
                            const TaskData& task, const TaskData* second, EstimatorCache& cache) {
  const UpdateRequest request{&task, second};
  UpdateAttempt attempt;
  estimate_updates(model, config, &request, 1, cache, &attempt);
  if (attempt.error) std::rethrow_exception(attempt.error);
  return std::move(*attempt.update);
}

}  // namespace ffrig
