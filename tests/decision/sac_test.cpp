// The networks' hand-written gradients, the attention's invariances, discrete SAC's losses, a
// chain MDP, and checkpoints.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <vector>

#include "nets.hpp"
#include "sac.hpp"

namespace iahrl::decision {
namespace {

ObsBatch random_batch(int B, int n, int m, int D, int F, uint64_t seed, double masked_share = 0.3) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  ObsBatch x;
  x.B = B;
  x.ego = Matrix(B * n, D);
  x.veh = Matrix(B * m, D);
  x.mask = Matrix(B, m);
  x.flat = Matrix(B, F);
  for (int i = 0; i < x.ego.size(); ++i) x.ego.data()[i] = g(rng);
  for (int i = 0; i < x.veh.size(); ++i) x.veh.data()[i] = g(rng);
  for (int i = 0; i < x.flat.size(); ++i) x.flat.data()[i] = g(rng);
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < m; ++j) x.mask(b, j) = u(rng) < masked_share ? 0.0 : 1.0;
  return x;
}

// d(sum w .* out)/d(params) by central differences against backward(), every parameter.
void gradient_check(Net& net, const ObsBatch& x) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  const Matrix out = net.forward(x);
  Matrix w(out.rows(), out.cols());
  for (int i = 0; i < w.size(); ++i) w.data()[i] = g(rng);
  Vector analytic = Vector::Zero(net.params().size());
  net.forward(x);
  net.backward(w, analytic);
  Vector& p = net.params();
  const double eps = 1e-6;
  int worst = -1;
  double worst_err = 0, worst_a = 0, worst_n = 0;
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    const double keep = p[k];
    p[k] = keep + eps;
    const double up = net.forward(x).cwiseProduct(w).sum();
    p[k] = keep - eps;
    const double down = net.forward(x).cwiseProduct(w).sum();
    p[k] = keep;
    const double numeric = (up - down) / (2 * eps);
    // relative error; gradients under 1e-4 are compared against that floor instead (central
    // differences carry ~1e-10 of rounding noise at this loss scale)
    const double err =
        std::abs(numeric - analytic[k]) / std::max(1e-4, std::abs(numeric) + std::abs(analytic[k]));
    if (err > worst_err) {
      worst_err = err;
      worst = static_cast<int>(k);
      worst_a = analytic[k];
      worst_n = numeric;
    }
  }
  EXPECT_LT(worst_err, 1e-5) << net.signature() << ": parameter " << worst << " of " << p.size()
                             << ": analytic " << worst_a << ", numeric " << worst_n;
}

TEST(Nets, AttentionGradientsMatchFiniteDifferencesForEveryParameter) {
  AttentionShape s;  // the paper's: n 2, m 5, D 12, Nq 6, dq = dv = 24, hidden 64
  auto net = make_attention_net(s, 3);
  gradient_check(*net, random_batch(3, s.n, s.m, s.D, 1, 11));
  AttentionShape lc = s;
  lc.n = 3;  // the lane change
  auto net3 = make_attention_net(lc, 4);
  gradient_check(*net3, random_batch(2, lc.n, lc.m, lc.D, 1, 12));
}

TEST(Nets, MlpGradientsMatchFiniteDifferencesForEveryParameter) {
  auto net = make_mlp_net(24, 32, 3, 7);
  gradient_check(*net, random_batch(4, 3, 1, 1, 24, 13));
}

// float32: the same parameters give the float64 outputs, attention and gradients (which the
// finite differences above check) to float32's precision; a checkpoint of one loads into the
// other (the parameters are float64 in both).
void float32_matches_float64(Net& f64, Net& f32, const ObsBatch& x) {
  ASSERT_EQ(f32.precision(), Precision::kFloat32);
  ASSERT_EQ(f64.signature(), f32.signature());
  ASSERT_EQ(f64.params(), f32.params()) << "same seed, same float64 parameters";
  const Matrix o64 = f64.forward(x), o32 = f32.forward(x);
  EXPECT_LT((o64 - o32).cwiseAbs().maxCoeff(), 1e-4 * std::max(1.0, o64.cwiseAbs().maxCoeff()));
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0, 1);
  Matrix w(o64.rows(), o64.cols());
  for (int i = 0; i < w.size(); ++i) w.data()[i] = g(rng);
  Vector g64 = Vector::Zero(f64.params().size()), g32 = Vector::Ones(f32.params().size());
  f64.backward(w, g64);
  f32.backward(w, g32);
  g32.array() -= 1.0;  // backward adds to what the gradient holds
  const double scale = g64.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  EXPECT_LT((g64 - g32).cwiseAbs().maxCoeff(), 1e-3 * scale) << f32.signature();
  for (int b = 0; b < x.B; ++b) EXPECT_NEAR(f64.attention(b, 0, 0), f32.attention(b, 0, 0), 1e-5);
}

TEST(Nets, Float32MatchesFloat64) {
  AttentionShape s;
  auto a64 = make_attention_net(s, 3), a32 = make_attention_net(s, 3, Precision::kFloat32);
  float32_matches_float64(*a64, *a32, random_batch(16, s.n, s.m, s.D, 1, 21));
  auto m64 = make_mlp_net(24, 32, 3, 7), m32 = make_mlp_net(24, 32, 3, 7, Precision::kFloat32);
  float32_matches_float64(*m64, *m32, random_batch(16, 3, 1, 1, 24, 22));
  EXPECT_EQ(parse_precision("float32"), Precision::kFloat32);
  for (Precision p : {Precision::kFloat64, Precision::kFloat32})
    EXPECT_EQ(parse_precision(precision_name(p)), p);
  EXPECT_THROW(parse_precision("half"), std::invalid_argument);
}

TEST(Nets, AttentionIsPermutationInvariantInTheVehiclesNotInTheEgo) {
  AttentionShape s;
  auto net = make_attention_net(s, 1);
  ObsBatch x = random_batch(2, s.n, s.m, s.D, 1, 21, 0.0);
  x.mask(0, 4) = 0;  // one padding slot in sample 0
  const Matrix out = net->forward(x);
  ObsBatch p = x;
  const int perm[5] = {3, 0, 4, 1, 2};
  for (int b = 0; b < 2; ++b)
    for (int j = 0; j < s.m; ++j) {
      p.veh.row(b * s.m + j) = x.veh.row(b * s.m + perm[j]);
      p.mask(b, j) = x.mask(b, perm[j]);
    }
  EXPECT_LT((net->forward(p) - out).cwiseAbs().maxCoeff(), 1e-12) << "vehicles in another order";
  ObsBatch e = x;
  e.ego.row(0).swap(e.ego.row(1));  // the two behaviours of sample 0 exchanged
  EXPECT_GT((net->forward(e) - out).row(0).cwiseAbs().maxCoeff(), 1e-6)
      << "the ego tokens are not a set";
  ObsBatch hidden = x;
  hidden.veh.row(4).setConstant(1e3);  // the masked vehicle of sample 0 changes: nothing happens
  EXPECT_LT((net->forward(hidden) - out).cwiseAbs().maxCoeff(), 1e-12);
  net->forward(x);
  double sum = 0;
  for (int j = 0; j < s.m; ++j) sum += net->attention(0, 0, j);
  EXPECT_GT(sum, 0);
  EXPECT_LT(sum, 1);
  EXPECT_EQ(net->attention(0, 0, 4), 0.0) << "no attention on padding";
}

Transition flat_transition(std::vector<double> s, int a, double r, std::vector<double> s2,
                           bool done) {
  Transition t;
  t.flat = std::move(s);
  t.flat2 = std::move(s2);
  t.action = a;
  t.reward = r;
  t.steps = 1;
  t.done = done;
  return t;
}

TEST(Sac, LossesOnAHandComputedBatch) {
  SacConfig c;
  c.gamma = 0.9;
  c.smdp_bootstrap = true;
  c.batch = 2;
  c.replay = 10;
  c.warmup = 0;
  DiscreteSac sac(c, make_mlp_net(2, 8, 2, 1), make_mlp_net(2, 8, 2, 2), 2);
  std::vector<Transition> ts{flat_transition({1, 0}, 0, 1.0, {0, 1}, false),
                             flat_transition({0, 1}, 1, -0.5, {1, 1}, true)};
  std::vector<const Transition*> batch{&ts[0], &ts[1]};
  // by hand, from the networks' outputs before the update
  const ObsBatch s = make_batch(batch, false, 2, 0, 0, 2), s2 = make_batch(batch, true, 2, 0, 0, 2);
  const Matrix q = sac.critic().forward(s), qt = sac.target().forward(s2);
  const Matrix l = sac.policy().forward(s), l2 = sac.policy().forward(s2);
  const double alpha = 0.4;
  auto pi = [](const Matrix& m, int b) {
    const double e0 = std::exp(m(b, 0)), e1 = std::exp(m(b, 1));
    return std::pair{e0 / (e0 + e1), e1 / (e0 + e1)};
  };
  const auto [a0, a1] = pi(l2, 0);
  const double v0 = a0 * (qt(0, 0) - alpha * std::log(a0)) + a1 * (qt(0, 1) - alpha * std::log(a1));
  const double y0 = 1.0 + 0.9 * v0, y1 = -0.5;
  const double critic = 0.5 * ((q(0, 0) - y0) * (q(0, 0) - y0) + (q(1, 1) - y1) * (q(1, 1) - y1));
  double policy = 0, entropy = 0;
  for (int b = 0; b < 2; ++b) {
    const auto [p0, p1] = pi(l, b);
    policy += 0.5 * (p0 * (alpha * std::log(p0) - q(b, 0)) + p1 * (alpha * std::log(p1) - q(b, 1)));
    entropy -= 0.5 * (p0 * std::log(p0) + p1 * std::log(p1));
  }
  const UpdateStats st = sac.update_on(batch);
  EXPECT_NEAR(st.critic_loss, critic, 1e-12);
  EXPECT_NEAR(st.policy_loss, policy, 1e-12);
  EXPECT_NEAR(st.entropy, entropy, 1e-12);
  EXPECT_NEAR(st.alpha, alpha, 1e-12);
  EXPECT_NEAR(st.alpha_loss, -std::log(alpha) * (sac.target_entropy() - entropy), 1e-12);
  EXPECT_NEAR(sac.target_entropy(), 0.6 * std::log(2.0), 1e-12);
  EXPECT_EQ(sac.updates(), 1);
}

// A chain of 6 states; "right" moves on, "left" back to the start; reaching the end pays 1 and
// ends the episode, every other step costs 0.01. Discrete SAC learns to go right from anywhere.
class SacPrecision : public ::testing::TestWithParam<Precision> {};

TEST_P(SacPrecision, SolvesAChainMdp) {
  const int N = 6;
  SacConfig c;
  c.gamma = 0.95;
  c.batch = 64;
  c.replay = 5000;
  c.warmup = 64;
  c.lr = 3e-3;
  c.lr_alpha = 3e-3;
  c.target_entropy_ratio = 0.3;
  c.tau = 0.02;
  c.seed = 9;
  DiscreteSac sac(c, make_mlp_net(N, 32, 2, 1, GetParam()), make_mlp_net(N, 32, 2, 2, GetParam()),
                  2);
  auto onehot = [&](int st) {
    std::vector<double> v(N, 0.0);
    v[static_cast<std::size_t>(st)] = 1;
    return v;
  };
  auto obs = [&](int st) {
    Transition t;
    t.flat = onehot(st);
    std::vector<const Transition*> one{&t};
    return make_batch(one, false, 2, 0, 0, N);
  };
  int st = 0;
  for (int step = 0; step < 10000; ++step) {
    const int a = sac.act(obs(st), false);
    const int next = a == 1 ? st + 1 : 0;
    const bool done = next == N - 1;
    sac.add(flat_transition(onehot(st), a, done ? 1.0 : -0.01, onehot(next), done));
    st = done ? 0 : next;
    if (sac.ready()) sac.update();
  }
  for (int s = 0; s < N - 1; ++s) {
    EXPECT_EQ(sac.act(obs(s), true), 1) << "state " << s;
    EXPECT_GT(sac.probabilities(obs(s))[1], 0.75) << "state " << s;
  }
}

INSTANTIATE_TEST_SUITE_P(Both, SacPrecision,
                         ::testing::Values(Precision::kFloat64, Precision::kFloat32),
                         [](const auto& info) { return precision_name(info.param); });

TEST(Sac, SamplingGivenProbabilitiesIsActing) {
  // Two agents with the same seed: one acts from the state, the other samples from the
  // probabilities computed first (the component's one forward pass per step). Same draws.
  const int N = 4;
  SacConfig c;
  c.seed = 21;
  DiscreteSac a(c, make_mlp_net(N, 16, 3, 1), make_mlp_net(N, 16, 3, 2), 3);
  DiscreteSac b(c, make_mlp_net(N, 16, 3, 1), make_mlp_net(N, 16, 3, 2), 3);
  std::vector<int> from_state, from_probabilities;
  for (int k = 0; k < 200; ++k) {
    Transition t;
    t.flat = {0.1 * k, 1.0, -0.5, static_cast<double>(k % 3)};
    std::vector<const Transition*> one{&t};
    const ObsBatch s = make_batch(one, false, 3, 0, 0, N);
    from_state.push_back(a.act(s, k % 5 == 0));
    from_probabilities.push_back(b.sample(b.probabilities(s), k % 5 == 0));
  }
  EXPECT_EQ(from_state, from_probabilities);
  EXPECT_GT(std::set<int>(from_state.begin(), from_state.end()).size(), 1u) << "not a constant";
}

TEST(Sac, CheckpointsRoundTripAndBadOnesAreNamed) {
  const auto dir = std::filesystem::temp_directory_path() / "iahrl_sac_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "a.ckpt").string();
  SacConfig c;
  c.batch = 2;
  c.replay = 10;
  c.warmup = 0;
  AttentionShape s;
  DiscreteSac a(c, make_attention_net(s, 1), make_attention_net(s, 2), 2);
  Transition t;
  t.ego.assign(static_cast<std::size_t>(s.n * s.D), 0.5);
  t.veh.assign(static_cast<std::size_t>(s.m * s.D), -0.25);
  t.mask.assign(static_cast<std::size_t>(s.m), 1.0);
  t.ego2 = t.ego;
  t.veh2 = t.veh;
  t.mask2 = t.mask;
  t.flat = {0.0};
  t.flat2 = {0.0};
  t.reward = 0.3;
  t.steps = 30;
  a.add(t);
  a.add(t);
  a.update();
  a.save(path, true);
  DiscreteSac b(c, make_attention_net(s, 7), make_attention_net(s, 8), 2);
  b.load(path);
  EXPECT_EQ(b.policy().params(), a.policy().params());
  EXPECT_EQ(b.target().params(), a.target().params());
  EXPECT_EQ(b.updates(), 1);
  EXPECT_EQ(b.buffer_size(), 2u);
  EXPECT_EQ(b.alpha(), a.alpha());
  const std::string policy = (dir / "a.policy").string();
  a.save_policy(policy);
  DiscreteSac e(c, make_attention_net(s, 9), make_attention_net(s, 10), 2);
  e.load(policy);
  EXPECT_EQ(e.policy().params(), a.policy().params()) << "a policy file sets the policy";
  EXPECT_LT(std::filesystem::file_size(policy), std::filesystem::file_size(path) / 2);
  auto error_of = [&](DiscreteSac& d, const std::string& p) {
    try {
      d.load(p);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  {  // one flipped byte
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  EXPECT_NE(error_of(b, path).find("checksum mismatch (corrupt)"), std::string::npos)
      << error_of(b, path);
  a.save(path, false);
  AttentionShape other = s;
  other.n = 3;
  DiscreteSac c3(c, make_attention_net(other, 1), make_attention_net(other, 2), 3);
  EXPECT_NE(error_of(c3, path).find("written for 'attention n=2"), std::string::npos)
      << error_of(c3, path);
  std::ofstream(dir / "junk.ckpt") << "not a checkpoint";
  EXPECT_NE(error_of(b, (dir / "junk.ckpt").string()).find("not an iahrl SAC checkpoint"),
            std::string::npos);
  EXPECT_NE(error_of(b, (dir / "missing.ckpt").string()).find("cannot be read"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Sac, MonteCarloTargetsAreTheDiscountedReturnsToTheEpisodesEnd) {
  std::vector<Transition> ep(3);
  const double r[3] = {1.0, -2.0, 0.5}, k[3] = {30, 30, 7};
  for (int i = 0; i < 3; ++i) {
    ep[static_cast<std::size_t>(i)].reward = r[i];
    ep[static_cast<std::size_t>(i)].steps = k[i];
  }
  to_monte_carlo(ep, 0.99);
  const double g2 = 0.5, g1 = -2.0 + std::pow(0.99, 30) * g2, g0 = 1.0 + std::pow(0.99, 30) * g1;
  EXPECT_NEAR(ep[2].reward, g2, 1e-12);
  EXPECT_NEAR(ep[1].reward, g1, 1e-12);
  EXPECT_NEAR(ep[0].reward, g0, 1e-12);
  for (const Transition& t : ep) EXPECT_TRUE(t.done);
}

TEST(Sac, IntraOptionTransitionsRunFromEachLaterStartToTheOptionsEnd) {
  Transition option;
  option.ego = {9.0};
  option.ego2 = {1.0, 2.0};
  option.veh2 = {3.0};
  option.mask2 = {1.0};
  option.flat2 = {4.0, 5.0};
  option.action = 1;
  option.steps = 10;
  option.done = true;
  std::vector<double> rewards(10);
  for (std::size_t j = 0; j < rewards.size(); ++j) rewards[j] = 0.1 * static_cast<double>(j) - 0.3;
  std::vector<OptionStart> starts(2);
  starts[0].offset = 3;
  starts[0].obs.ego = {7.0};
  starts[1].offset = 9;
  starts[1].obs.ego = {8.0};
  const double gamma = 0.99;
  const std::vector<Transition> out = intra_option(option, rewards, starts, gamma);
  ASSERT_EQ(out.size(), 2u);
  for (std::size_t s = 0; s < 2; ++s) {
    double expected = 0;
    for (std::size_t j = starts[s].offset; j < 10; ++j)
      expected += std::pow(gamma, static_cast<double>(j - starts[s].offset)) * rewards[j];
    EXPECT_NEAR(out[s].reward, expected, 1e-12);
    EXPECT_EQ(out[s].steps, static_cast<double>(10 - starts[s].offset));
    EXPECT_EQ(out[s].ego, starts[s].obs.ego);  // s: the start's own observation
    EXPECT_EQ(out[s].ego2, option.ego2);       // s': the option's
    EXPECT_EQ(out[s].veh2, option.veh2);
    EXPECT_EQ(out[s].mask2, option.mask2);
    EXPECT_EQ(out[s].flat2, option.flat2);
    EXPECT_EQ(out[s].action, 1);
    EXPECT_TRUE(out[s].done);
  }
  // the last start's transition is one step: its reward is the option's last
  EXPECT_NEAR(out[1].reward, rewards[9], 1e-12);
  // the discounted rewards split at a start: the option's reward = head + gamma^i * the start's
  double whole = 0, head = 0;
  for (std::size_t j = 0; j < 10; ++j) {
    whole += std::pow(gamma, static_cast<double>(j)) * rewards[j];
    if (j < 3) head += std::pow(gamma, static_cast<double>(j)) * rewards[j];
  }
  EXPECT_NEAR(whole, head + std::pow(gamma, 3) * out[0].reward, 1e-12);
  EXPECT_NEAR(discounted_sum(rewards, 0, gamma), whole, 1e-12);  // the option's own reward
  EXPECT_EQ(discounted_sum(rewards, 10, gamma), 0.0);            // nothing after its end
  // a start at the option's own beginning or after its end is refused
  std::vector<OptionStart> bad(1);
  bad[0].offset = 0;
  EXPECT_THROW(intra_option(option, rewards, bad, gamma), std::invalid_argument);
  bad[0].offset = 10;
  EXPECT_THROW(intra_option(option, rewards, bad, gamma), std::invalid_argument);
}

}  // namespace
}  // namespace iahrl::decision
