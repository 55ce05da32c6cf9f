#include "sac.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "iahrl/graph/atomic_file.hpp"
#include "iahrl/graph/crc32.hpp"

namespace iahrl::decision {

std::string SacConfig::validate() const {
  std::ostringstream o;
  if (!(gamma > 0 && gamma <= 1)) o << "gamma must be in (0, 1]; ";
  if (horizon_steps < 1) o << "horizon_steps must be >= 1; ";
  if (!(lr > 0 && lr_alpha >= 0)) o << "learning rates must be > 0; ";
  if (batch < 1 || replay < batch) o << "need 1 <= batch <= replay; ";
  if (warmup < 0) o << "warmup must be >= 0; ";
  if (!(tau > 0 && tau <= 1)) o << "tau must be in (0, 1]; ";
  if (!(alpha0 > 0)) o << "alpha0 must be > 0; ";
  if (!(target_entropy_ratio > 0 && target_entropy_ratio < 1))
    o << "target_entropy_ratio must be in (0, 1); ";
  std::string s = o.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

Adam::Adam(Eigen::Index size, double lr_, double b1_, double b2_, double eps_)
    : m(Vector::Zero(size)), v(Vector::Zero(size)), lr(lr_), b1(b1_), b2(b2_), eps(eps_) {}

void Adam::step(Vector& p, const Vector& g) {
  ++t;
  m = b1 * m + (1 - b1) * g;
  v = b2 * v + (1 - b2) * g.cwiseProduct(g);
  const double c1 = 1 - std::pow(b1, static_cast<double>(t)),
               c2 = 1 - std::pow(b2, static_cast<double>(t));
  p.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + eps);
}

namespace {

Vector softmax_row(const Matrix& logits, int b) {
  const Eigen::RowVectorXd r = logits.row(b);
  const double mx = r.maxCoeff();
  Vector e = (r.array() - mx).exp().matrix().transpose();
  return e / e.sum();
}

}  // namespace

ObsBatch make_batch(const std::vector<const Transition*>& ts, bool next, int n, int m, int D,
                    int F) {
  ObsBatch x;
  x.B = static_cast<int>(ts.size());
  x.ego.resize(x.B * n, D);
  x.veh.resize(x.B * m, D);
  x.mask.resize(x.B, m);
  x.flat.resize(x.B, F);
  for (int b = 0; b < x.B; ++b) {
    const Transition& t = *ts[static_cast<std::size_t>(b)];
    const auto& ego = next ? t.ego2 : t.ego;
    const auto& veh = next ? t.veh2 : t.veh;
    const auto& mask = next ? t.mask2 : t.mask;
    const auto& flat = next ? t.flat2 : t.flat;
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < D; ++d) x.ego(b * n + i, d) = ego[static_cast<std::size_t>(i * D + d)];
    for (int j = 0; j < m; ++j) {
      for (int d = 0; d < D; ++d) x.veh(b * m + j, d) = veh[static_cast<std::size_t>(j * D + d)];
      x.mask(b, j) = mask[static_cast<std::size_t>(j)];
    }
    for (int f = 0; f < F; ++f) x.flat(b, f) = flat[static_cast<std::size_t>(f)];
  }
  return x;
}

void to_monte_carlo(std::vector<Transition>& episode, double gamma) {
  double g = 0;
  for (auto it = episode.rbegin(); it != episode.rend(); ++it) {
    g = it->reward + std::pow(gamma, it->steps) * g;
    it->reward = g;
    it->done = true;
  }
}

double discounted_sum(const std::vector<double>& rewards, std::size_t from, double gamma) {
  double sum = 0, discount = 1;
  for (std::size_t j = from; j < rewards.size(); ++j, discount *= gamma)
    sum += discount * rewards[j];
  return sum;
}

std::vector<Transition> intra_option(const Transition& option, const std::vector<double>& rewards,
                                     std::vector<OptionStart> starts, double gamma) {
  std::vector<Transition> out;
  out.reserve(starts.size());
  for (OptionStart& start : starts) {
    if (start.offset == 0 || start.offset >= rewards.size())
      throw std::invalid_argument("intra_option: a start " + std::to_string(start.offset) +
                                  " steps into an option of " + std::to_string(rewards.size()));
    Transition t = std::move(start.obs);
    t.ego2 = option.ego2;
    t.veh2 = option.veh2;
    t.mask2 = option.mask2;
    t.flat2 = option.flat2;
    t.action = option.action;
    t.reward = discounted_sum(rewards, start.offset, gamma);
    t.steps = static_cast<double>(rewards.size() - start.offset);
    t.done = option.done;
    out.push_back(std::move(t));
  }
  return out;
}

DiscreteSac::DiscreteSac(const SacConfig& config, std::unique_ptr<Net> policy,
                         std::unique_ptr<Net> critic, int actions)
    : cfg_(config),
      n_(actions),
      policy_(std::move(policy)),
      critic_(std::move(critic)),
      rng_(config.seed) {
  if (const std::string p = cfg_.validate(); !p.empty()) throw std::invalid_argument(p);
  // An update allocates Eigen temporaries of a few hundred KiB; glibc would serve each with a
  // fresh mmap (and page faults) and trim it back. Keep them on the heap (measured: 2.5x faster).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  target_ = critic_->clone();
  policy_opt_ = Adam(policy_->params().size(), cfg_.lr, cfg_.beta1, cfg_.beta2, cfg_.adam_eps);
  critic_opt_ = Adam(critic_->params().size(), cfg_.lr, cfg_.beta1, cfg_.beta2, cfg_.adam_eps);
  log_alpha_ = std::log(cfg_.alpha0);
  alpha_opt_ = Adam(1, cfg_.lr_alpha, cfg_.beta1, cfg_.beta2, cfg_.adam_eps);
  target_entropy_ = cfg_.target_entropy_ratio * std::log(static_cast<double>(n_));
}

Vector DiscreteSac::probabilities(const ObsBatch& s) { return softmax_row(policy_->forward(s), 0); }

int DiscreteSac::act(const ObsBatch& s, bool greedy) { return sample(probabilities(s), greedy); }

int DiscreteSac::sample(const Vector& p, bool greedy) {
  if (greedy) {
    Eigen::Index best;
    p.maxCoeff(&best);
    return static_cast<int>(best);
  }
  const double u = static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
  double acc = 0;
  for (int z = 0; z < n_; ++z) {
    acc += p[z];
    if (u < acc) return z;
  }
  return n_ - 1;
}

void DiscreteSac::add(Transition t) {
  if (static_cast<int64_t>(buffer_.size()) < cfg_.replay) {
    buffer_.push_back(std::move(t));
  } else {
    buffer_[next_] = std::move(t);
    next_ = (next_ + 1) % buffer_.size();
  }
}

ObsBatch DiscreteSac::batch_of(const std::vector<const Transition*>& ts, bool next) const {
  const Transition& t = *ts.front();
  const int m = static_cast<int>(t.mask.size());
  const int D = t.ego.empty() ? 0 : static_cast<int>(t.ego.size()) / n_;
  return make_batch(ts, next, n_, m, D, static_cast<int>(t.flat.size()));
}

UpdateStats DiscreteSac::update() {
  std::vector<const Transition*> batch;
  for (int64_t b = 0; b < cfg_.batch; ++b) batch.push_back(&buffer_[rng_() % buffer_.size()]);
  return update_on(batch);
}

UpdateStats DiscreteSac::update_on(const std::vector<const Transition*>& ts) {
  UpdateStats st;
  const int B = static_cast<int>(ts.size());
  const ObsBatch s = batch_of(ts, false), s2 = batch_of(ts, true);
  const double alpha = std::exp(log_alpha_);
  st.alpha = alpha;

  // Target: r + gamma^k (1 - done) sum_z pi(z|s') (Qbar(s', z) - alpha log pi(z|s')).
  const Matrix logits2 = policy_->forward(s2);
  const Matrix qt = target_->forward(s2);
  Vector y(B);
  for (int b = 0; b < B; ++b) {
    const Transition& t = *ts[static_cast<std::size_t>(b)];
    const Vector p = softmax_row(logits2, b);
    double v = 0;
    for (int z = 0; z < n_; ++z) v += p[z] * (qt(b, z) - alpha * std::log(std::max(p[z], 1e-12)));
    const double discount = cfg_.smdp_bootstrap ? std::pow(cfg_.gamma, t.steps) : cfg_.gamma;
    y[b] = t.reward + (t.done ? 0.0 : discount * v);
  }

  // Critic: mean squared error on the taken actions.
  const Matrix q = critic_->forward(s);
  Matrix dq = Matrix::Zero(B, n_);
  for (int b = 0; b < B; ++b) {
    const int a = ts[static_cast<std::size_t>(b)]->action;
    const double e = q(b, a) - y[b];
    st.critic_loss += e * e / B;
    dq(b, a) = 2 * e / B;
    st.mean_q += q(b, a) / B;
  }
  Vector gc = Vector::Zero(critic_->params().size());
  critic_->backward(dq, gc);
  critic_opt_.step(critic_->params(), gc);

  // Policy: mean over the batch of sum_z pi (alpha log pi - Q), Q from the critic before its step.
  const Matrix logits = policy_->forward(s);
  Matrix dl(B, n_);
  double entropy = 0;
  for (int b = 0; b < B; ++b) {
    const Vector p = softmax_row(logits, b);
    Vector g(n_);
    double loss = 0, mean_g = 0;
    for (int z = 0; z < n_; ++z) {
      const double lp = std::log(std::max(p[z], 1e-12));
      loss += p[z] * (alpha * lp - q(b, z));
      entropy -= p[z] * lp / B;
      g[z] = alpha * (lp + 1) - q(b, z);
      mean_g += p[z] * g[z];
    }
    st.policy_loss += loss / B;
    for (int z = 0; z < n_; ++z) dl(b, z) = p[z] * (g[z] - mean_g) / B;
  }
  Vector gp = Vector::Zero(policy_->params().size());
  policy_->backward(dl, gp);
  policy_opt_.step(policy_->params(), gp);

  // Temperature: J(log alpha) = -log alpha (target - H), so dJ/dlog alpha = H - target.
  st.entropy = entropy;
  st.alpha_loss = -log_alpha_ * (target_entropy_ - entropy);
  if (cfg_.lr_alpha > 0) {
    Vector la(1), ga(1);
    la[0] = log_alpha_;
    ga[0] = entropy - target_entropy_;
    alpha_opt_.step(la, ga);
    log_alpha_ = la[0];
  }

  // Polyak averaging of the target critic.
  target_->params() = (1 - cfg_.tau) * target_->params() + cfg_.tau * critic_->params();
  ++updates_;
  return st;
}

// --- checkpoints -------------------------------------------------------------------------------

namespace {

constexpr char kMagic[8] = {'I', 'A', 'H', 'R', 'L', 'S', 'A', 'C'};
constexpr char kPolicyMagic[8] = {'I', 'A', 'H', 'R', 'L', 'P', 'O', 'L'};
constexpr uint32_t kVersion = 2;

struct Out {
  std::string b;
  template <class T>
  void pod(const T& v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod(static_cast<uint64_t>(s.size()));
    b += s;
  }
  void vec(const Vector& v) {
    pod(static_cast<uint64_t>(v.size()));
    b.append(reinterpret_cast<const char*>(v.data()),
             sizeof(double) * static_cast<std::size_t>(v.size()));
  }
  void dvec(const std::vector<double>& v) {
    pod(static_cast<uint64_t>(v.size()));
    b.append(reinterpret_cast<const char*>(v.data()), sizeof(double) * v.size());
  }
  void adam(const Adam& a) {
    vec(a.m);
    vec(a.v);
    pod(a.t);
  }
};

struct In {
  const std::string& b;
  std::size_t at = 0;
  std::string file;
  // (at <= b.size() always; comparing against what is left cannot overflow as at + n can)
  void need(std::size_t n) {
    if (n > b.size() - at) throw std::runtime_error("checkpoint " + file + ": truncated");
  }
  // n doubles, without overflowing n * sizeof(double)
  void need_doubles(uint64_t n) {
    if (n > (b.size() - at) / sizeof(double))
      throw std::runtime_error("checkpoint " + file + ": truncated");
  }
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::string str() {
    const auto n = pod<uint64_t>();
    need(n);
    std::string s = b.substr(at, n);
    at += n;
    return s;
  }
  Vector vec(Eigen::Index expected, const char* what) {
    const auto n = pod<uint64_t>();
    if (static_cast<Eigen::Index>(n) != expected)
      throw std::runtime_error("checkpoint " + file + ": " + what + " has " + std::to_string(n) +
                               " values, this network has " + std::to_string(expected));
    need_doubles(n);
    Vector v(static_cast<Eigen::Index>(n));
    if (n > 0) std::memcpy(v.data(), b.data() + at, n * sizeof(double));  // data() may be null
    at += n * sizeof(double);
    return v;
  }
  std::vector<double> dvec() {
    const auto n = pod<uint64_t>();
    need_doubles(n);
    std::vector<double> v(n);
    if (n > 0) std::memcpy(v.data(), b.data() + at, n * sizeof(double));  // data() may be null
    at += n * sizeof(double);
    return v;
  }
  void adam(Adam& a, Eigen::Index size, const char* what) {
    a.m = vec(size, what);
    a.v = vec(size, what);
    a.t = pod<int64_t>();
  }
};

}  // namespace

namespace {
void write_with_crc(const std::string& path, Out& o);
}  // namespace

void DiscreteSac::save(const std::string& path, bool with_replay) const {
  Out o;
  o.b.append(kMagic, sizeof kMagic);
  o.pod(kVersion);
  o.str(policy_->signature());
  o.str(critic_->signature());
  o.pod(static_cast<int32_t>(n_));
  o.vec(policy_->params());
  o.vec(critic_->params());
  o.vec(target_->params());
  o.adam(policy_opt_);
  o.adam(critic_opt_);
  o.pod(log_alpha_);
  o.adam(alpha_opt_);
  o.pod(updates_);
  o.pod(env_steps);
  std::ostringstream rng;
  rng << rng_;
  o.str(rng.str());
  o.pod(static_cast<uint64_t>(with_replay ? buffer_.size() : 0));
  o.pod(static_cast<uint64_t>(next_));
  if (with_replay) {
    for (const Transition& t : buffer_) {
      for (const auto* v : {&t.ego, &t.veh, &t.mask, &t.flat, &t.ego2, &t.veh2, &t.mask2, &t.flat2})
        o.dvec(*v);
      o.pod(static_cast<int32_t>(t.action));
      o.pod(t.reward);
      o.pod(t.steps);
      o.pod(static_cast<uint8_t>(t.done));
    }
  }
  write_with_crc(path, o);
}

void DiscreteSac::save_policy(const std::string& path) const {
  Out o;
  o.b.append(kPolicyMagic, sizeof kPolicyMagic);
  o.pod(kVersion);
  o.str(policy_->signature());
  o.pod(static_cast<int32_t>(n_));
  o.vec(policy_->params());
  write_with_crc(path, o);
}

namespace {

void write_with_crc(const std::string& path, Out& o) {
  o.pod(iahrl::graph::crc32_of(std::as_bytes(std::span(o.b))));
  try {
    iahrl::graph::write_file_atomic(path, std::string_view(o.b.data(), o.b.size()));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("checkpoint " + path + ": " + e.what());
  }
}

}  // namespace

void DiscreteSac::load(const std::string& path) {
  std::string b;
  try {
    b = iahrl::graph::read_file(path);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("checkpoint " + path + ": cannot be read");
  }
  const bool policy_only = b.size() >= sizeof kPolicyMagic + 8 &&
                           std::memcmp(b.data(), kPolicyMagic, sizeof kPolicyMagic) == 0;
  if (!policy_only &&
      (b.size() < sizeof kMagic + 8 || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0))
    throw std::runtime_error("checkpoint " + path + ": not an iahrl SAC checkpoint or policy file");
  uint32_t stored;
  std::memcpy(&stored, b.data() + b.size() - 4, 4);
  if (iahrl::graph::crc32_of(std::as_bytes(std::span(b).first(b.size() - 4))) != stored)
    throw std::runtime_error("checkpoint " + path + ": checksum mismatch (corrupt)");
  In in{b, sizeof kMagic, path};
  if (const auto v = in.pod<uint32_t>(); v != kVersion)
    throw std::runtime_error("checkpoint " + path + ": version " + std::to_string(v) +
                             ", expected " + std::to_string(kVersion));
  if (policy_only) {
    const std::string ps = in.str();
    if (ps != policy_->signature())
      throw std::runtime_error("checkpoint " + path + ": written for '" + ps + "', this run has '" +
                               policy_->signature() + "'");
    if (in.pod<int32_t>() != n_)
      throw std::runtime_error("checkpoint " + path + ": another action count");
    policy_->params() = in.vec(policy_->params().size(), "the policy");
    return;
  }
  const std::string ps = in.str(), cs = in.str();
  if (ps != policy_->signature() || cs != critic_->signature())
    throw std::runtime_error("checkpoint " + path + ": written for '" + ps + "', this run has '" +
                             policy_->signature() + "'");
  if (in.pod<int32_t>() != n_)
    throw std::runtime_error("checkpoint " + path + ": another action count");
  policy_->params() = in.vec(policy_->params().size(), "the policy");
  critic_->params() = in.vec(critic_->params().size(), "the critic");
  target_->params() = in.vec(target_->params().size(), "the target critic");
  in.adam(policy_opt_, policy_->params().size(), "the policy's Adam state");
  in.adam(critic_opt_, critic_->params().size(), "the critic's Adam state");
  log_alpha_ = in.pod<double>();
  in.adam(alpha_opt_, 1, "the temperature's Adam state");
  updates_ = in.pod<int64_t>();
  env_steps = in.pod<int64_t>();
  std::istringstream rng(in.str());
  rng >> rng_;
  const auto count = in.pod<uint64_t>();
  next_ = static_cast<std::size_t>(in.pod<uint64_t>());
  buffer_.clear();
  for (uint64_t k = 0; k < count; ++k) {
    Transition t;
    for (auto* v : {&t.ego, &t.veh, &t.mask, &t.flat, &t.ego2, &t.veh2, &t.mask2, &t.flat2})
      *v = in.dvec();
    t.action = in.pod<int32_t>();
    t.reward = in.pod<double>();
    t.steps = in.pod<double>();
    t.done = in.pod<uint8_t>() != 0;
    buffer_.push_back(std::move(t));
  }
  if (next_ >= std::max<std::size_t>(1, buffer_.size())) next_ = 0;
}

}  // namespace iahrl::decision
