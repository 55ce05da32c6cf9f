#include "nets.hpp"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

namespace iahrl::decision {

std::size_t MlpLayout::size() const {
  return static_cast<std::size_t>(hidden * in + hidden + hidden * hidden + hidden + out * hidden +
                                  out);
}

namespace {

using Map = Eigen::Map<Matrix>;
using CMap = Eigen::Map<const Matrix>;
using VMap = Eigen::Map<Vector>;
using CVMap = Eigen::Map<const Vector>;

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

// Forward/backward of one MLP over rows of X, with the activations kept.
struct MlpPass {
  Matrix z1, h1, z2, h2;  // pre-activations and ReLU outputs
  Matrix x;               // the input

  Matrix forward(const Vector& p, const MlpLayout& l, const Matrix& X) {
    x = X;
    std::size_t o = l.offset;
    CMap W1(p.data() + o, l.hidden, l.in);
    o += static_cast<std::size_t>(l.hidden * l.in);
    CVMap b1(p.data() + o, l.hidden);
    o += static_cast<std::size_t>(l.hidden);
    CMap W2(p.data() + o, l.hidden, l.hidden);
    o += static_cast<std::size_t>(l.hidden * l.hidden);
    CVMap b2(p.data() + o, l.hidden);
    o += static_cast<std::size_t>(l.hidden);
    CMap W3(p.data() + o, l.out, l.hidden);
    o += static_cast<std::size_t>(l.out * l.hidden);
    CVMap b3(p.data() + o, l.out);
    z1 = (X * W1.transpose()).rowwise() + b1.transpose();
    h1 = z1.cwiseMax(0.0);
    z2 = (h1 * W2.transpose()).rowwise() + b2.transpose();
    h2 = z2.cwiseMax(0.0);
    return (h2 * W3.transpose()).rowwise() + b3.transpose();
  }

  // Adds the parameter gradients to g; returns dX when asked.
  Matrix backward(const Vector& p, const MlpLayout& l, const Matrix& dY, Vector& g, bool want_dx) {
    std::size_t o = l.offset;
    const std::size_t oW1 = o, ob1 = oW1 + static_cast<std::size_t>(l.hidden * l.in);
    const std::size_t oW2 = ob1 + static_cast<std::size_t>(l.hidden);
    const std::size_t ob2 = oW2 + static_cast<std::size_t>(l.hidden * l.hidden);
    const std::size_t oW3 = ob2 + static_cast<std::size_t>(l.hidden);
    const std::size_t ob3 = oW3 + static_cast<std::size_t>(l.out * l.hidden);
    CMap W1(p.data() + oW1, l.hidden, l.in), W2(p.data() + oW2, l.hidden, l.hidden),
        W3(p.data() + oW3, l.out, l.hidden);
    Map(g.data() + oW3, l.out, l.hidden) += dY.transpose() * h2;
    VMap(g.data() + ob3, l.out) += dY.colwise().sum().transpose();
    Matrix dz2 = (dY * W3).cwiseProduct((z2.array() > 0).cast<double>().matrix());
    Map(g.data() + oW2, l.hidden, l.hidden) += dz2.transpose() * h1;
    VMap(g.data() + ob2, l.hidden) += dz2.colwise().sum().transpose();
    Matrix dz1 = (dz2 * W2).cwiseProduct((z1.array() > 0).cast<double>().matrix());
    Map(g.data() + oW1, l.hidden, l.in) += dz1.transpose() * x;
    VMap(g.data() + ob1, l.hidden) += dz1.colwise().sum().transpose();
    return want_dx ? Matrix(dz1 * W1) : Matrix();
  }
};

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
    return pass_.forward(p_, l_, x.flat);
  }
  void backward(const Matrix& dout, Vector& grad) override {
    pass_.backward(p_, l_, dout, grad, false);
  }
  std::unique_ptr<Net> clone() const override { return std::make_unique<MlpNet>(*this); }
  std::string signature() const override {
    return "mlp in=" + std::to_string(l_.in) + " hidden=" + std::to_string(l_.hidden) +
           " out=" + std::to_string(l_.out);
  }
  double attention(int, int, int) const override { return 0.0; }
  MlpNet(const MlpNet& o) : l_(o.l_), p_(o.p_) {}

 private:
  MlpLayout l_;
  Vector p_;
  MlpPass pass_;
};

class AttentionNet final : public Net {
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
  double attention(int b, int i, int j) const override {
    return A_[static_cast<std::size_t>(b * s_.n + i)](0, j + 1);
  }

  Matrix forward(const ObsBatch& x) override {
    const int B = x.B, n = s_.n, m = s_.m, nq = s_.nq;
    if (x.ego.rows() != B * n || x.ego.cols() != s_.D || x.veh.rows() != B * m ||
        x.veh.cols() != s_.D || x.mask.rows() != B || x.mask.cols() != m)
      throw std::invalid_argument("AttentionNet: the batch does not match " + signature());
    B_ = B;
    mask_ = x.mask;
    CMap eta(p_.data() + eta_, nq - 1, s_.D);
    eta_in_ = eta;
    Qe_ = pq_e_.forward(p_, q_, x.ego);
    Qeta_ = pq_eta_.forward(p_, q_, eta_in_);
    Ke_ = pk_e_.forward(p_, k_, x.ego);
    Kx_ = pk_x_.forward(p_, k_, x.veh);
    Ve_ = pv_e_.forward(p_, v_, x.ego);
    Vx_ = pv_x_.forward(p_, v_, x.veh);
    A_.assign(static_cast<std::size_t>(B * n), Matrix());
    z_ = Matrix::Zero(B, n * nq * s_.dv);
    for (int b = 0; b < B; ++b) {
      for (int i = 0; i < n; ++i) {
        const Matrix Q = query(b, i), K = keys(b, i), V = values(b, i);
        Matrix S = Q * K.transpose();  // nq x (m + 1)
        Matrix A(nq, m + 1);
        for (int r = 0; r < nq; ++r) {
          double mx = S(r, 0);
          for (int j = 1; j <= m; ++j)
            if (mask_(b, j - 1) > 0.5) mx = std::max(mx, S(r, j));
          double sum = 0;
          for (int j = 0; j <= m; ++j) {
            const bool on = j == 0 || mask_(b, j - 1) > 0.5;
            A(r, j) = on ? std::exp(S(r, j) - mx) : 0.0;
            sum += A(r, j);
          }
          A.row(r) /= sum;
        }
        const Matrix O = A * V;  // nq x dv
        for (int r = 0; r < nq; ++r) z_.block(b, (i * nq + r) * s_.dv, 1, s_.dv) = O.row(r);
        A_[static_cast<std::size_t>(b * n + i)] = std::move(A);
      }
    }
    CMap WA(p_.data() + wa_, n, n * nq * s_.dv);
    CVMap bA(p_.data() + ba_, n);
    return (z_ * WA.transpose()).rowwise() + bA.transpose();
  }

  void backward(const Matrix& dout, Vector& g) override {
    const int B = B_, n = s_.n, m = s_.m, nq = s_.nq, dv = s_.dv, dq = s_.dq;
    CMap WA(p_.data() + wa_, n, n * nq * dv);
    Map(g.data() + wa_, n, n * nq * dv) += dout.transpose() * z_;
    VMap(g.data() + ba_, n) += dout.colwise().sum().transpose();
    const Matrix dz = dout * WA;  // B x (n nq dv)
    Matrix dQe = Matrix::Zero(B * n, dq), dQeta = Matrix::Zero(nq - 1, dq);
    Matrix dKe = Matrix::Zero(B * n, dq), dKx = Matrix::Zero(B * m, dq);
    Matrix dVe = Matrix::Zero(B * n, dv), dVx = Matrix::Zero(B * m, dv);
    for (int b = 0; b < B; ++b) {
      for (int i = 0; i < n; ++i) {
        const Matrix Q = query(b, i), K = keys(b, i), V = values(b, i);
        const Matrix& A = A_[static_cast<std::size_t>(b * n + i)];
        Matrix dO(nq, dv);
        for (int r = 0; r < nq; ++r) dO.row(r) = dz.block(b, (i * nq + r) * dv, 1, dv);
        const Matrix dA = dO * V.transpose();  // nq x (m + 1)
        const Matrix dV = A.transpose() * dO;  // (m + 1) x dv
        Matrix dS(nq, m + 1);
        for (int r = 0; r < nq; ++r) {
          const double dot = dA.row(r).dot(A.row(r));
          for (int j = 0; j <= m; ++j)
            dS(r, j) = A(r, j) * (dA(r, j) - dot);  // 0 where masked (A = 0)
        }
        const Matrix dQ = dS * K;              // nq x dq
        const Matrix dK = dS.transpose() * Q;  // (m + 1) x dq
        dQe.row(b * n + i) += dQ.row(0);
        dQeta += dQ.bottomRows(nq - 1);
        dKe.row(b * n + i) += dK.row(0);
        dKx.middleRows(b * m, m) += dK.bottomRows(m);
        dVe.row(b * n + i) += dV.row(0);
        dVx.middleRows(b * m, m) += dV.bottomRows(m);
      }
    }
    pq_e_.backward(p_, q_, dQe, g, false);
    const Matrix deta = pq_eta_.backward(p_, q_, dQeta, g, true);
    Map(g.data() + eta_, nq - 1, s_.D) += deta;
    pk_e_.backward(p_, k_, dKe, g, false);
    pk_x_.backward(p_, k_, dKx, g, false);
    pv_e_.backward(p_, v_, dVe, g, false);
    pv_x_.backward(p_, v_, dVx, g, false);
  }

 private:
  Matrix query(int b, int i) const {
    Matrix Q(s_.nq, s_.dq);
    Q.row(0) = Qe_.row(b * s_.n + i);
    Q.bottomRows(s_.nq - 1) = Qeta_;
    return Q;
  }
  Matrix keys(int b, int i) const {
    Matrix K(s_.m + 1, s_.dq);
    K.row(0) = Ke_.row(b * s_.n + i);
    K.bottomRows(s_.m) = Kx_.middleRows(b * s_.m, s_.m);
    return K;
  }
  Matrix values(int b, int i) const {
    Matrix V(s_.m + 1, s_.dv);
    V.row(0) = Ve_.row(b * s_.n + i);
    V.bottomRows(s_.m) = Vx_.middleRows(b * s_.m, s_.m);
    return V;
  }

  AttentionShape s_;
  MlpLayout q_, k_, v_;
  std::size_t eta_ = 0, wa_ = 0, ba_ = 0;
  Vector p_;
  // the last forward
  int B_ = 0;
  Matrix mask_, eta_in_, Qe_, Qeta_, Ke_, Kx_, Ve_, Vx_, z_;
  std::vector<Matrix> A_;
  MlpPass pq_e_, pq_eta_, pk_e_, pk_x_, pv_e_, pv_x_;
};

}  // namespace

std::unique_ptr<Net> make_attention_net(const AttentionShape& shape, uint64_t seed) {
  return std::make_unique<AttentionNet>(shape, seed);
}
std::unique_ptr<Net> make_mlp_net(int inputs, int hidden, int outputs, uint64_t seed) {
  return std::make_unique<MlpNet>(inputs, hidden, outputs, seed);
}

}  // namespace iahrl::decision
