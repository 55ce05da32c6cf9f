// The hand-written networks against PyTorch: the same weights and inputs give the same outputs
// and gradients to 1e-6 (tests/decision/golden/networks.txt, from tools/golden/export_golden.py).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "nets.hpp"

namespace iahrl::decision {
namespace {

std::map<std::string, std::vector<double>> read_golden() {
  std::ifstream f(IAHRL_GOLDEN_FILE);
  EXPECT_TRUE(f.good()) << IAHRL_GOLDEN_FILE;
  std::map<std::string, std::vector<double>> out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string name;
    std::size_t n;
    in >> name >> n;
    std::vector<double> v(n);
    for (double& x : v) in >> x;
    out[name] = v;
  }
  return out;
}

Matrix rows(const std::vector<double>& v, int r, int c) {  // row-major values
  Matrix m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = v[static_cast<std::size_t>(i * c + j)];
  return m;
}

TEST(Golden, AttentionMatchesPyTorch) {
  auto g = read_golden();
  const auto& sh = g.at("shape");
  AttentionShape s;
  s.n = static_cast<int>(sh[0]);
  s.m = static_cast<int>(sh[1]);
  s.D = static_cast<int>(sh[2]);
  s.nq = static_cast<int>(sh[3]);
  s.dq = static_cast<int>(sh[4]);
  s.dv = static_cast<int>(sh[5]);
  s.hidden = static_cast<int>(sh[6]);
  const int B = static_cast<int>(sh[7]);
  auto net = make_attention_net(s, 0);
  ASSERT_EQ(static_cast<std::size_t>(net->params().size()), g.at("params").size())
      << "the same layout";
  net->params() = Eigen::Map<const Vector>(g.at("params").data(), net->params().size());
  ObsBatch x;
  x.B = B;
  x.ego = rows(g.at("ego"), B * s.n, s.D);
  x.veh = rows(g.at("veh"), B * s.m, s.D);
  x.mask = rows(g.at("mask"), B, s.m);
  x.flat = Matrix::Zero(B, 1);
  const Matrix out = net->forward(x);
  const Matrix want = rows(g.at("out"), B, s.n);
  EXPECT_LT((out - want).cwiseAbs().maxCoeff(), 1e-6);
  Vector grad = Vector::Zero(net->params().size());
  net->backward(rows(g.at("w"), B, s.n), grad);
  const Eigen::Map<const Vector> want_grad(g.at("grad").data(), grad.size());
  EXPECT_LT((grad - want_grad).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Golden, MlpMatchesPyTorch) {
  auto g = read_golden();
  const int B = static_cast<int>(g.at("shape")[7]);
  auto net = make_mlp_net(6, 8, 2, 0);
  ASSERT_EQ(static_cast<std::size_t>(net->params().size()), g.at("mlp_params").size());
  net->params() = Eigen::Map<const Vector>(g.at("mlp_params").data(), net->params().size());
  ObsBatch x;
  x.B = B;
  x.flat = rows(g.at("mlp_in"), B, 6);
  EXPECT_LT((net->forward(x) - rows(g.at("mlp_out"), B, 2)).cwiseAbs().maxCoeff(), 1e-6);
  Vector grad = Vector::Zero(net->params().size());
  net->backward(rows(g.at("mlp_w"), B, 2), grad);
  EXPECT_LT(
      (grad - Eigen::Map<const Vector>(g.at("mlp_grad").data(), grad.size())).cwiseAbs().maxCoeff(),
      1e-6);
}

}  // namespace
}  // namespace iahrl::decision
