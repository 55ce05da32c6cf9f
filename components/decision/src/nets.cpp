#include "nets.hpp"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace iahrl::decision {

std::size_t MlpLayout::size() const {
  return static_cast<std::size_t>(hidden * in + hidden + hidden * hidden + hidden + out * hidden +
                                  out);
}

namespace {

// Uniform(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases (PyTorch's Linear default).
void init_uniform(Vector& p, std::size_t offset, std::size_t count, int fan_in,
                  std::mt19937_64& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
  for (std::size_t i = 0; i < count; ++i) {
    const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
    p[static_cast<Eigen::Index>(offset + i)] = (2 * u - 1) * bound;
  }
}

void init_mlp(Vector& p, const MlpLayout& l, std::mt19937_64& rng) {
  std::size_t o = l.offset;
  init_uniform(p, o, static_cast<std::size_t>(l.hidden * l.in + l.hidden), l.in, rng);
  o += static_cast<std::size_t>(l.hidden * l.in + l.hidden);
  init_uniform(p, o, static_cast<std::size_t>(l.hidden * l.hidden + l.hidden), l.hidden, rng);
  o += static_cast<std::size_t>(l.hidden * l.hidden + l.hidden);
  init_uniform(p, o, static_cast<std::size_t>(l.out * l.hidden + l.out), l.hidden, rng);
}

// The arithmetic of a network in scalar type S (double or float). The parameters (and the
// gradients handed back) stay double everywhere else (Adam, Polyak, checkpoints); a float net
// computes on a float copy of them, made at each forward().
template <typename S>
struct Types {
  using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using RM = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using V = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Map = Eigen::Map<M>;
  using CMap = Eigen::Map<const M>;
  using VMap = Eigen::Map<V>;
  using CVMap = Eigen::Map<const V>;
};

// The working parameters and gradient of a net in S: for double the net's own vector, for float
// a copy (params) and a buffer added into the caller's gradient (grad).
template <typename S>
struct Working {
  typename Types<S>::V pf, gf;
  const typename Types<S>::V& params(const Vector& p) {
    if constexpr (std::is_same_v<S, double>) {
      return p;
    } else {
      pf = p.cast<S>();
      return pf;
    }
  }
  typename Types<S>::V& grad(Vector& g) {
    if constexpr (std::is_same_v<S, double>) {
      return g;
    } else {
      gf.setZero(g.size());
      return gf;
    }
  }
  void done(Vector& g) {
    if constexpr (!std::is_same_v<S, double>) g += gf.template cast<double>();
  }
  template <typename From>
  static typename Types<S>::M input(const From& x) {
    return x.template cast<S>();
  }
};

// Forward/backward of one MLP over rows of X, with the activations kept.
template <typename S>
struct MlpPass {
  using T = Types<S>;
  typename T::M z1, h1, z2, h2;  // pre-activations and ReLU outputs
  typename T::M x;               // the input

  typename T::M forward(const typename T::V& p, const MlpLayout& l, const typename T::M& X) {
    x = X;
    std::size_t o = l.offset;
    typename T::CMap W1(p.data() + o, l.hidden, l.in);
    o += static_cast<std::size_t>(l.hidden * l.in);
    typename T::CVMap b1(p.data() + o, l.hidden);
    o += static_cast<std::size_t>(l.hidden);
    typename T::CMap W2(p.data() + o, l.hidden, l.hidden);
    o += static_cast<std::size_t>(l.hidden * l.hidden);
    typename T::CVMap b2(p.data() + o, l.hidden);
    o += static_cast<std::size_t>(l.hidden);
    typename T::CMap W3(p.data() + o, l.out, l.hidden);
    o += static_cast<std::size_t>(l.out * l.hidden);
    typename T::CVMap b3(p.data() + o, l.out);
    z1.noalias() = X * W1.transpose();
    z1.rowwise() += b1.transpose();
    h1 = z1.cwiseMax(S(0));
    z2.noalias() = h1 * W2.transpose();
    z2.rowwise() += b2.transpose();
    h2 = z2.cwiseMax(S(0));
    typename T::M y = h2 * W3.transpose();
    y.rowwise() += b3.transpose();
    return y;
  }

  // Adds the parameter gradients to g; returns dX when asked.
  typename T::M backward(const typename T::V& p, const MlpLayout& l, const typename T::M& dY,
                         typename T::V& g, bool want_dx) {
    const std::size_t oW1 = l.offset, ob1 = oW1 + static_cast<std::size_t>(l.hidden * l.in);
    const std::size_t oW2 = ob1 + static_cast<std::size_t>(l.hidden);
    const std::size_t ob2 = oW2 + static_cast<std::size_t>(l.hidden * l.hidden);
    const std::size_t oW3 = ob2 + static_cast<std::size_t>(l.hidden);
    const std::size_t ob3 = oW3 + static_cast<std::size_t>(l.out * l.hidden);
    typename T::CMap W1(p.data() + oW1, l.hidden, l.in), W2(p.data() + oW2, l.hidden, l.hidden),
        W3(p.data() + oW3, l.out, l.hidden);
    typename T::Map(g.data() + oW3, l.out, l.hidden).noalias() += dY.transpose() * h2;
    typename T::VMap(g.data() + ob3, l.out) += dY.colwise().sum().transpose();
    typename T::M dz2 = (dY * W3).cwiseProduct((z2.array() > S(0)).template cast<S>().matrix());
    typename T::Map(g.data() + oW2, l.hidden, l.hidden).noalias() += dz2.transpose() * h1;
    typename T::VMap(g.data() + ob2, l.hidden) += dz2.colwise().sum().transpose();
    typename T::M dz1 = (dz2 * W2).cwiseProduct((z1.array() > S(0)).template cast<S>().matrix());
    typename T::Map(g.data() + oW1, l.hidden, l.in).noalias() += dz1.transpose() * x;
    typename T::VMap(g.data() + ob1, l.hidden) += dz1.colwise().sum().transpose();
    return want_dx ? typename T::M(dz1 * W1) : typename T::M();
  }
};

template <typename S>
class MlpNet final : public Net {
 public:
  MlpNet(int in, int hidden, int out, uint64_t seed) : l_{in, hidden, out, 0} {
    p_ = Vector::Zero(static_cast<Eigen::Index>(l_.size()));
    std::mt19937_64 rng(seed);
    init_mlp(p_, l_, rng);
  }
  Vector& params() override { return p_; }
  const Vector& params() const override { return p_; }
  Matrix forward(const ObsBatch& x) override {
    if (x.flat.cols() != l_.in)
      throw std::invalid_argument("MlpNet: " + std::to_string(x.flat.cols()) +
                                  " inputs, expected " + std::to_string(l_.in));
    const auto& p = w_.params(p_);
    return pass_.forward(p, l_, Working<S>::input(x.flat)).template cast<double>();
  }
  void backward(const Matrix& dout, Vector& grad) override {
    const auto& p = std::is_same_v<S, double> ? w_.params(p_) : w_.pf;
    pass_.backward(p, l_, Working<S>::input(dout), w_.grad(grad), false);
    w_.done(grad);
  }
  std::unique_ptr<Net> clone() const override { return std::make_unique<MlpNet>(*this); }
  std::string signature() const override {
    return "mlp in=" + std::to_string(l_.in) + " hidden=" + std::to_string(l_.hidden) +
           " out=" + std::to_string(l_.out);
  }
  Precision precision() const override {
    return std::is_same_v<S, double> ? Precision::kFloat64 : Precision::kFloat32;
  }
  double attention(int, int, int) const override { return 0.0; }
  MlpNet(const MlpNet& o) : l_(o.l_), p_(o.p_) {}

 private:
  MlpLayout l_;
  Vector p_;
  MlpPass<S> pass_;
  Working<S> w_;
};

template <typename S>
class AttentionNet final : public Net {
  using T = Types<S>;

 public:
  AttentionNet(const AttentionShape& s, uint64_t seed) : s_(s) {
    std::size_t o = 0;
    q_ = {s.D, s.hidden, s.dq, o};
    o += q_.size();
    k_ = {s.D, s.hidden, s.dq, o};
    o += k_.size();
    v_ = {s.D, s.hidden, s.dv, o};
    o += v_.size();
    eta_ = o;
    o += static_cast<std::size_t>((s.nq - 1) * s.D);
    wa_ = o;
    o += static_cast<std::size_t>(s.n * s.n * s.nq * s.dv);
    ba_ = o;
    o += static_cast<std::size_t>(s.n);
    p_ = Vector::Zero(static_cast<Eigen::Index>(o));
    std::mt19937_64 rng(seed);
    init_mlp(p_, q_, rng);
    init_mlp(p_, k_, rng);
    init_mlp(p_, v_, rng);
    init_uniform(p_, eta_, static_cast<std::size_t>((s.nq - 1) * s.D), 1, rng);  // U(-1, 1)
    init_uniform(p_, wa_, static_cast<std::size_t>(s.n * s.n * s.nq * s.dv + s.n),
                 s.n * s.nq * s.dv, rng);
  }
  AttentionNet(const AttentionNet& o)
      : s_(o.s_), q_(o.q_), k_(o.k_), v_(o.v_), eta_(o.eta_), wa_(o.wa_), ba_(o.ba_), p_(o.p_) {}

  Vector& params() override { return p_; }
  const Vector& params() const override { return p_; }
  std::unique_ptr<Net> clone() const override { return std::make_unique<AttentionNet>(*this); }
  std::string signature() const override {
    std::ostringstream o;
    o << "attention n=" << s_.n << " m=" << s_.m << " D=" << s_.D << " nq=" << s_.nq
      << " dq=" << s_.dq << " dv=" << s_.dv << " hidden=" << s_.hidden;
    return o.str();
  }
  Precision precision() const override {
    return std::is_same_v<S, double> ? Precision::kFloat64 : Precision::kFloat32;
  }
  double attention(int b, int i, int j) const override {
    return static_cast<double>(A_(static_cast<Eigen::Index>((b * s_.n + i) * s_.nq), j + 1));
  }

  Matrix forward(const ObsBatch& x) override {
    const int B = x.B, n = s_.n, m = s_.m, nq = s_.nq, dv = s_.dv;
    if (x.ego.rows() != B * n || x.ego.cols() != s_.D || x.veh.rows() != B * m ||
        x.veh.cols() != s_.D || x.mask.rows() != B || x.mask.cols() != m)
      throw std::invalid_argument("AttentionNet: the batch does not match " + signature());
    const typename T::V& p = w_.params(p_);
    B_ = B;
    mask_ = x.mask;
    eta_in_ = typename T::CMap(p.data() + eta_, nq - 1, s_.D);
    // every token of the batch through each MLP in one pass (single large products)
    const typename T::M ego = Working<S>::input(x.ego), veh = Working<S>::input(x.veh);
    Qe_ = pq_e_.forward(p, q_, ego);
    Qeta_ = pq_eta_.forward(p, q_, eta_in_);
    Ke_ = pk_e_.forward(p, k_, ego);
    Kx_ = pk_x_.forward(p, k_, veh);
    Ve_ = pv_e_.forward(p, v_, ego);
    Vx_ = pv_x_.forward(p, v_, veh);
    // A_: row (b n + i) nq + r is query r of behaviour i in sample b over [ego_i; vehicles]
    A_.resize(B * n * nq, m + 1);
    z_.resize(B, n * nq * dv);  // row-major: row b is the (b n + i) nq + r rows of O, dv each
    Eigen::Map<typename T::RM> O(z_.data(), B * n * nq, dv);
    Qb_.resize(nq, s_.dq);
    Kb_.resize(m + 1, s_.dq);
    Vb_.resize(m + 1, dv);
    Sb_.resize(nq, m + 1);
    Qb_.bottomRows(nq - 1) = Qeta_;
    for (int b = 0; b < B; ++b) {
      Kb_.bottomRows(m) = Kx_.middleRows(b * m, m);
      Vb_.bottomRows(m) = Vx_.middleRows(b * m, m);
      for (int i = 0; i < n; ++i) {
        Qb_.row(0) = Qe_.row(b * n + i);
        Kb_.row(0) = Ke_.row(b * n + i);
        Vb_.row(0) = Ve_.row(b * n + i);
        Sb_.noalias() = Qb_ * Kb_.transpose();  // nq x (m + 1)
        auto A = A_.middleRows((b * n + i) * nq, nq);
        for (int r = 0; r < nq; ++r) {
          S mx = Sb_(r, 0);
          for (int j = 1; j <= m; ++j)
            if (mask_(b, j - 1) > 0.5) mx = std::max(mx, Sb_(r, j));
          S sum = 0;
          for (int j = 0; j <= m; ++j) {
            const bool on = j == 0 || mask_(b, j - 1) > 0.5;
            A(r, j) = on ? std::exp(Sb_(r, j) - mx) : S(0);
            sum += A(r, j);
          }
          A.row(r) /= sum;
        }
        O.middleRows((b * n + i) * nq, nq).noalias() = A * Vb_;  // nq x dv
      }
    }
    typename T::CMap WA(p.data() + wa_, n, n * nq * dv);
    typename T::CVMap bA(p.data() + ba_, n);
    typename T::M out = z_ * WA.transpose();
    out.rowwise() += bA.transpose();
    return out.template cast<double>();
  }

  void backward(const Matrix& dout_d, Vector& grad) override {
    const int B = B_, n = s_.n, m = s_.m, nq = s_.nq, dv = s_.dv, dq = s_.dq;
    const typename T::V& p = std::is_same_v<S, double> ? w_.params(p_) : w_.pf;
    typename T::V& g = w_.grad(grad);
    const typename T::M dout = Working<S>::input(dout_d);
    typename T::CMap WA(p.data() + wa_, n, n * nq * dv);
    typename T::Map(g.data() + wa_, n, n * nq * dv).noalias() += dout.transpose() * z_;
    typename T::VMap(g.data() + ba_, n) += dout.colwise().sum().transpose();
    typename T::RM dz = dout * WA;  // B x (n nq dv), row-major like z_
    Eigen::Map<const typename T::RM> dO(dz.data(), B * n * nq, dv);
    typename T::M dQe = T::M::Zero(B * n, dq), dQeta = T::M::Zero(nq - 1, dq);
    typename T::M dKe = T::M::Zero(B * n, dq), dKx = T::M::Zero(B * m, dq);
    typename T::M dVe = T::M::Zero(B * n, dv), dVx = T::M::Zero(B * m, dv);
    typename T::M dA(nq, m + 1), dV(m + 1, dv), dS(nq, m + 1), dQ(nq, dq), dK(m + 1, dq);
    Qb_.bottomRows(nq - 1) = Qeta_;
    for (int b = 0; b < B; ++b) {
      Kb_.bottomRows(m) = Kx_.middleRows(b * m, m);
      Vb_.bottomRows(m) = Vx_.middleRows(b * m, m);
      for (int i = 0; i < n; ++i) {
        Qb_.row(0) = Qe_.row(b * n + i);
        Kb_.row(0) = Ke_.row(b * n + i);
        Vb_.row(0) = Ve_.row(b * n + i);
        const auto A = A_.middleRows((b * n + i) * nq, nq);
        const auto dOb = dO.middleRows((b * n + i) * nq, nq);
        dA.noalias() = dOb * Vb_.transpose();  // nq x (m + 1)
        dV.noalias() = A.transpose() * dOb;    // (m + 1) x dv
        for (int r = 0; r < nq; ++r) {
          const S dot = dA.row(r).dot(A.row(r));
          for (int j = 0; j <= m; ++j) dS(r, j) = A(r, j) * (dA(r, j) - dot);  // 0 where masked
        }
        dQ.noalias() = dS * Kb_;              // nq x dq
        dK.noalias() = dS.transpose() * Qb_;  // (m + 1) x dq
        dQe.row(b * n + i) += dQ.row(0);
        dQeta += dQ.bottomRows(nq - 1);
        dKe.row(b * n + i) += dK.row(0);
        dKx.middleRows(b * m, m) += dK.bottomRows(m);
        dVe.row(b * n + i) += dV.row(0);
        dVx.middleRows(b * m, m) += dV.bottomRows(m);
      }
    }
    pq_e_.backward(p, q_, dQe, g, false);
    const typename T::M deta = pq_eta_.backward(p, q_, dQeta, g, true);
    typename T::Map(g.data() + eta_, nq - 1, s_.D) += deta;
    pk_e_.backward(p, k_, dKe, g, false);
    pk_x_.backward(p, k_, dKx, g, false);
    pv_e_.backward(p, v_, dVe, g, false);
    pv_x_.backward(p, v_, dVx, g, false);
    w_.done(grad);
  }

 private:
  AttentionShape s_;
  MlpLayout q_, k_, v_;
  std::size_t eta_ = 0, wa_ = 0, ba_ = 0;
  Vector p_;
  Working<S> w_;
  // the last forward
  int B_ = 0;
  Matrix mask_;
  typename T::M eta_in_, Qe_, Qeta_, Ke_, Kx_, Ve_, Vx_, A_;
  typename T::RM z_;
  typename T::M Qb_, Kb_, Vb_, Sb_;  // one (b, i): [ego; seeds] queries, [ego; vehicles] keys
  MlpPass<S> pq_e_, pq_eta_, pk_e_, pk_x_, pv_e_, pv_x_;
};

}  // namespace

std::unique_ptr<Net> make_attention_net(const AttentionShape& shape, uint64_t seed,
                                        Precision precision) {
  if (precision == Precision::kFloat32) return std::make_unique<AttentionNet<float>>(shape, seed);
  return std::make_unique<AttentionNet<double>>(shape, seed);
}
std::unique_ptr<Net> make_mlp_net(int inputs, int hidden, int outputs, uint64_t seed,
                                  Precision precision) {
  if (precision == Precision::kFloat32)
    return std::make_unique<MlpNet<float>>(inputs, hidden, outputs, seed);
  return std::make_unique<MlpNet<double>>(inputs, hidden, outputs, seed);
}

Precision parse_precision(const std::string& name) {
  if (name == "float64") return Precision::kFloat64;
  if (name == "float32") return Precision::kFloat32;
  throw std::invalid_argument("precision must be float64 or float32 (got '" + name + "')");
}

const char* precision_name(Precision p) { return p == Precision::kFloat32 ? "float32" : "float64"; }

}  // namespace iahrl::decision
