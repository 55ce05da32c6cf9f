// iahrl_clone_policy: the high level's policy network fitted to the oracle's choices (behaviour
// cloning), from the decisions `iahrl_rollout --record` wrote. What it answers: can the network,
// from the observation it is given, tell the decisions where a behaviour other than the default
// one is needed? (If a cloned policy cannot beat always-go, the observation is the limit; if it
// can, the reinforcement learning is.) The result is a policy file that `iahrl_rollout --policy
// file:P` and the evaluation bringups (decision.checkpoint=P) load like a trained one.
//
//   iahrl_clone_policy --data D.csv [--data E.csv]... --out P.policy [--kind iahrl|hctrl]
//       [--hidden 64] [--epochs 60] [--batch 128] [--lr 0.001] [--seed 0] [--valid 0.2]
//       [--critical-weight 0]
//
// --fit choice (default): the target of a decision is uniform over the behaviours the oracle
// ranked best (ties share it), cross-entropy. --fit value: the network's n outputs regress, for
// every behaviour k, what its branch achieved: 1 - step_cost x the episode's steps for a success,
// 0 otherwise (squared error; each record holds every behaviour's branch from the same state, so
// the outputs estimate Q(s, k) of "k for H steps, then the continuation"), and the policy file's
// greedy choice is the highest estimate: one step of policy improvement over always-continuing.
// --utility key takes the key's value itself instead (with records of `--objective discounted`:
// each branch's discounted return from the decision, the training objective).
// A clone of the oracle's choices picks the likelier best behaviour; the value fit picks the
// better one in expectation, which is what matters when the future is uncertain.
// A decision is critical when some behaviour ranks below the best in the key's class (it would
// collide, or fail, where another would not); --critical-weight W weighs those 1 + W. Decisions
// are split into training and validation by their episode seed; the parameters of the epoch with
// the lowest validation loss are kept.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "observation.hpp"
#include "sac.hpp"

namespace {

using namespace iahrl::decision;

struct Options {
  std::vector<std::string> data;
  std::string out, kind = "iahrl";
  int hidden = 64, epochs = 60, batch = 128;
  double lr = 1e-3, valid = 0.2, critical_weight = 0, step_cost = 0.0005;
  std::string fit = "choice", utility = "success";
  uint64_t seed = 0;
};

[[noreturn]] void usage(const std::string& problem) {
  std::fprintf(stderr,
               "iahrl_clone_policy: %s\n"
               "usage: iahrl_clone_policy --data FILE [--data FILE]... --out P.policy\n"
               "         [--kind iahrl|hctrl (iahrl)] [--hidden N (64)] [--epochs N (60)]\n"
               "         [--batch N (128)] [--lr X (0.001)] [--seed S (0)] [--valid F (0.2)]\n"
               "         [--critical-weight W (0)] [--fit choice|value|advantage (choice)]\n"
               "         [--step-cost C (0.0005)] [--utility success|key (success)]\n",
               problem.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    auto number = [&]() -> double {
      const std::string v = value();
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0') usage(a + ": not a number: " + v);
      return x;
    };
    if (a == "--data")
      o.data.push_back(value());
    else if (a == "--out")
      o.out = value();
    else if (a == "--kind")
      o.kind = value();
    else if (a == "--hidden")
      o.hidden = static_cast<int>(number());
    else if (a == "--epochs")
      o.epochs = static_cast<int>(number());
    else if (a == "--batch")
      o.batch = static_cast<int>(number());
    else if (a == "--lr")
      o.lr = number();
    else if (a == "--seed")
      o.seed = static_cast<uint64_t>(number());
    else if (a == "--valid")
      o.valid = number();
    else if (a == "--critical-weight")
      o.critical_weight = number();
    else if (a == "--fit")
      o.fit = value();
    else if (a == "--utility")
      o.utility = value();
    else if (a == "--step-cost")
      o.step_cost = number();
    else if (a == "-h" || a == "--help")
      usage("the policy network fitted to the oracle's recorded choices");
    else
      usage("unknown argument " + a);
  }
  if (o.data.empty()) usage("--data is required");
  if (o.out.empty()) usage("--out is required");
  if (o.kind != "iahrl" && o.kind != "hctrl") usage("--kind must be iahrl or hctrl");
  if (o.hidden < 1 || o.epochs < 1 || o.batch < 1)
    usage("--hidden, --epochs, --batch must be >= 1");
  if (!(o.lr > 0)) usage("--lr must be > 0");
  if (!(o.valid > 0 && o.valid < 1)) usage("--valid must be in (0, 1)");
  if (o.critical_weight < 0) usage("--critical-weight must be >= 0");
  if (o.fit != "choice" && o.fit != "value" && o.fit != "advantage")
    usage("--fit must be choice, value or advantage");
  if (!(o.step_cost >= 0)) usage("--step-cost must be >= 0");
  if (o.utility != "success" && o.utility != "key") usage("--utility must be success or key");
  return o;
}

struct Decision {
  uint64_t seed = 0;
  Transition obs;
  std::vector<double> target;   // over the behaviours
  std::vector<int> cls;         // the key's class per behaviour
  std::vector<double> utility;  // --fit value: per behaviour, success (1 - step cost x steps) or 0
  int best = 0;
  bool critical = false;
  double weight = 1;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  return f;
}

// Reads a --record file; the layout (actions, vehicles, points) comes from its header.
void read(const std::string& path, const Options& o, ObservationLayout& layout, bool& have_layout,
          std::vector<Decision>& out) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot be read");
  std::string line;
  if (!std::getline(f, line)) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> h = split(line);
  auto count = [&](const std::string& prefix) {
    return static_cast<int>(std::count_if(
        h.begin(), h.end(), [&](const std::string& c) { return c.rfind(prefix, 0) == 0; }));
  };
  ObservationLayout l;
  l.actions = count("class_");
  l.vehicles = count("mask_");
  if (l.actions < 1 || l.vehicles < 1 || h.size() < 5 || h[0] != "seed" || h[4] != "best")
    throw std::runtime_error(path + ": not an iahrl_rollout --record file");
  const int ego = count("ego_"), veh = count("veh_"), flat = count("flat_");
  if (ego % (2 * l.actions) != 0 || veh != ego / l.actions * l.vehicles ||
      flat != l.vehicles * 5 + 1)
    throw std::runtime_error(path + ": inconsistent observation columns");
  l.points = ego / l.actions / 2;
  if (have_layout &&
      (l.actions != layout.actions || l.vehicles != layout.vehicles || l.points != layout.points))
    throw std::runtime_error(path + ": another layout than the first --data file");
  layout = l;
  have_layout = true;
  const std::size_t expected = 5 + 2 * static_cast<std::size_t>(l.actions) +
                               static_cast<std::size_t>(ego + veh + l.vehicles + flat);
  int row = 1;
  while (std::getline(f, line)) {
    ++row;
    const std::vector<std::string> v = split(line);
    if (v.size() != expected)
      throw std::runtime_error(path + ":" + std::to_string(row) + ": " + std::to_string(v.size()) +
                               " fields, expected " + std::to_string(expected));
    Decision d;
    d.seed = std::stoull(v[0]);
    std::vector<std::pair<int, double>> keys;
    std::size_t c = 5;
    for (int k = 0; k < l.actions; ++k, c += 2)
      keys.emplace_back(std::stoi(v[c]), std::stod(v[c + 1]));
    auto take = [&](int n, std::vector<double>& dst) {
      for (int i = 0; i < n; ++i) dst.push_back(std::stod(v[c++]));
    };
    take(ego, d.obs.ego);
    take(veh, d.obs.veh);
    take(l.vehicles, d.obs.mask);
    take(flat, d.obs.flat);
    const auto best = *std::max_element(keys.begin(), keys.end());
    d.target.assign(static_cast<std::size_t>(l.actions), 0.0);
    int ties = 0;
    for (int k = 0; k < l.actions; ++k) {
      const auto& key = keys[static_cast<std::size_t>(k)];
      d.cls.push_back(key.first);
      if (key.first == best.first && std::abs(key.second - best.second) <= 1e-9) {
        d.target[static_cast<std::size_t>(k)] = 1;
        ++ties;
      }
      if (key.first < best.first) d.critical = true;
    }
    for (double& t : d.target) t /= ties;
    for (const auto& key : keys)  // a success's value is minus its episode's steps
      d.utility.push_back(o.utility == "key" ? key.second
                          : key.first == 2   ? 1.0 + o.step_cost * key.second
                                             : 0.0);
    d.best = std::stoi(v[4]);
    out.push_back(std::move(d));
  }
}

// --fit value: the squared error of every output; --fit advantage: of every output's difference
// from the outputs' mean against the utilities' (the paired differences, where the outcome both
// branches share cancels), plus 0.1 x the error of the mean.
bool advantage_only = false;

double value_loss(const Eigen::RowVectorXd& r, const std::vector<double>& u) {
  const auto n = static_cast<double>(r.size());
  if (!advantage_only) {
    double l = 0;
    for (Eigen::Index k = 0; k < r.size(); ++k)
      l += std::pow(r[k] - u[static_cast<std::size_t>(k)], 2);
    return l / n;
  }
  double mr = r.mean(), mu = 0;
  for (double x : u) mu += x / n;
  double l = 0.1 * std::pow(mr - mu, 2);
  for (Eigen::Index k = 0; k < r.size(); ++k)
    l += std::pow((r[k] - mr) - (u[static_cast<std::size_t>(k)] - mu), 2) / n;
  return l;
}

Eigen::RowVectorXd value_gradient(const Eigen::RowVectorXd& r, const std::vector<double>& u) {
  const Eigen::Index n = r.size();
  Eigen::RowVectorXd g(n);
  if (!advantage_only) {
    for (Eigen::Index k = 0; k < n; ++k) g[k] = 2 * (r[k] - u[static_cast<std::size_t>(k)]) / n;
    return g;
  }
  const double mr = r.mean();
  double mu = 0;
  for (double x : u) mu += x / static_cast<double>(n);
  // d/dr_j of sum_k (e_k)^2 / n with e_k = (r_k - mr) - (u_k - mu): sum_k e_k = 0, so 2 e_j / n
  for (Eigen::Index k = 0; k < n; ++k)
    g[k] = 2 * ((r[k] - mr) - (u[static_cast<std::size_t>(k)] - mu)) / static_cast<double>(n) +
           0.2 * (mr - mu) / static_cast<double>(n);
  return g;
}

struct Eval {
  double loss = 0;              // weighted cross-entropy
  double in_best = 0;           // the argmax is one of the best behaviours
  double mistakes = 0;          // critical decisions whose argmax ranks below the best class
  double default_mistakes = 0;  // the same for always behaviour 0
  int critical = 0;
};

Eval evaluate(DiscreteSac& agent, const std::vector<const Decision*>& ds, int n, bool value) {
  Eval e;
  if (ds.empty()) return e;
  std::vector<const Transition*> ts;
  for (const Decision* d : ds) ts.push_back(&d->obs);
  const Transition& t0 = ds.front()->obs;
  const ObsBatch x =
      make_batch(ts, false, n, static_cast<int>(t0.mask.size()),
                 static_cast<int>(t0.ego.size()) / n, static_cast<int>(t0.flat.size()));
  const Matrix logits = agent.policy().forward(x);
  double wsum = 0;
  for (std::size_t b = 0; b < ds.size(); ++b) {
    const Decision& d = *ds[b];
    const Eigen::RowVectorXd r = logits.row(static_cast<Eigen::Index>(b));
    const double mx = r.maxCoeff();
    const double lse = mx + std::log((r.array() - mx).exp().sum());
    Eigen::Index arg;
    r.maxCoeff(&arg);
    if (value) {
      e.loss += d.weight * value_loss(r, d.utility);
    } else {
      for (int k = 0; k < n; ++k)
        e.loss -= d.weight * d.target[static_cast<std::size_t>(k)] * (r[k] - lse);
    }
    wsum += d.weight;
    e.in_best += d.target[static_cast<std::size_t>(arg)] > 0 ? 1 : 0;
    if (d.critical) {
      ++e.critical;
      const int top = *std::max_element(d.cls.begin(), d.cls.end());
      if (d.cls[static_cast<std::size_t>(arg)] < top) e.mistakes += 1;
      if (d.cls[0] < top) e.default_mistakes += 1;
    }
  }
  e.loss /= wsum;
  e.in_best /= static_cast<double>(ds.size());
  if (e.critical > 0) {
    e.mistakes /= e.critical;
    e.default_mistakes /= e.critical;
  }
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    ObservationLayout layout;
    bool have_layout = false;
    std::vector<Decision> all;
    for (const std::string& f : o.data) read(f, o, layout, have_layout, all);
    if (all.empty()) throw std::runtime_error("no decisions in the --data files");
    const int n = layout.actions;
    std::vector<const Decision*> train, valid;
    for (Decision& d : all) {
      d.weight = 1 + (d.critical ? o.critical_weight : 0.0);
      // split by episode seed (a fixed hash, so a seed is on one side in every run)
      const uint64_t h = (d.seed + 0x9E3779B97F4A7C15ULL) * 0xBF58476D1CE4E5B9ULL;
      ((h >> 33) % 1000 < static_cast<uint64_t>(o.valid * 1000) ? valid : train).push_back(&d);
    }
    if (train.empty() || valid.empty())
      throw std::runtime_error("too few episodes for a training and a validation split");
    auto critical = [](const std::vector<const Decision*>& v) {
      return std::count_if(v.begin(), v.end(), [](const Decision* d) { return d->critical; });
    };
    std::printf(
        "%zu decisions (%ld critical) for training, %zu (%ld critical) for validation; "
        "%d behaviours, %d vehicles, %d points\n",
        train.size(), static_cast<long>(critical(train)), valid.size(),
        static_cast<long>(critical(valid)), n, layout.vehicles, layout.points);
    const bool value = o.fit != "choice";
    advantage_only = o.fit == "advantage";
    SacConfig cfg;
    cfg.seed = o.seed;
    std::unique_ptr<DiscreteSac> agent = make_agent(o.kind, layout, o.hidden, cfg);
    Net& net = agent->policy();
    Adam adam(net.params().size(), o.lr, 0.9, 0.999, 1e-8);
    std::mt19937_64 rng(o.seed);
    std::vector<std::size_t> order(train.size());
    std::iota(order.begin(), order.end(), 0);
    Vector best_params = net.params();
    double best_loss = evaluate(*agent, valid, n, value).loss;
    int best_epoch = 0;
    for (int epoch = 1; epoch <= o.epochs; ++epoch) {
      std::shuffle(order.begin(), order.end(), rng);
      for (std::size_t s = 0; s < order.size(); s += static_cast<std::size_t>(o.batch)) {
        const std::size_t e = std::min(order.size(), s + static_cast<std::size_t>(o.batch));
        std::vector<const Transition*> ts;
        double wsum = 0;
        for (std::size_t i = s; i < e; ++i) {
          ts.push_back(&train[order[i]]->obs);
          wsum += train[order[i]]->weight;
        }
        const Transition& t0 = *ts.front();
        const ObsBatch x =
            make_batch(ts, false, n, layout.vehicles, static_cast<int>(t0.ego.size()) / n,
                       static_cast<int>(t0.flat.size()));
        const Matrix logits = net.forward(x);
        Matrix dl(x.B, n);
        for (int b = 0; b < x.B; ++b) {
          const Decision& d = *train[order[s + static_cast<std::size_t>(b)]];
          const Eigen::RowVectorXd r = logits.row(b);
          const Eigen::RowVectorXd p = (r.array() - r.maxCoeff()).exp().matrix();
          const double z = p.sum();
          const Eigen::RowVectorXd vg = value ? value_gradient(r, d.utility) : Eigen::RowVectorXd();
          for (int k = 0; k < n; ++k) {
            const auto kk = static_cast<std::size_t>(k);
            dl(b, k) =
                value ? d.weight * vg[k] / wsum : d.weight * (p[k] / z - d.target[kk]) / wsum;
          }
        }
        Vector g = Vector::Zero(net.params().size());
        net.backward(dl, g);
        adam.step(net.params(), g);
      }
      const Eval tr = evaluate(*agent, train, n, value), va = evaluate(*agent, valid, n, value);
      if (va.loss < best_loss) {
        best_loss = va.loss;
        best_params = net.params();
        best_epoch = epoch;
      }
      if (epoch == 1 || epoch % 10 == 0 || epoch == o.epochs)
        std::printf(
            "epoch %3d  train loss %.4f best %.3f mistakes %.3f | valid loss %.4f best %.3f "
            "mistakes %.3f (always-0 %.3f of %d critical)\n",
            epoch, tr.loss, tr.in_best, tr.mistakes, va.loss, va.in_best, va.mistakes,
            va.default_mistakes, va.critical);
    }
    net.params() = best_params;
    const Eval va = evaluate(*agent, valid, n, value);
    agent->save_policy(o.out);
    std::printf(
        "kept epoch %d (validation loss %.4f, best choice %.3f, critical mistakes %.3f vs "
        "always-0 %.3f): %s\n",
        best_epoch, va.loss, va.in_best, va.mistakes, va.default_mistakes, o.out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iahrl_clone_policy: %s\n", e.what());
    return 1;
  }
  return 0;
}
