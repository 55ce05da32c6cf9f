#pragma once
// Discrete soft actor-critic (Christodoulou 2019) with exact expectations over the n actions,
// for the high level: a policy network (softmax over its n outputs), a critic (n Q-values) and
// its Polyak-averaged target, a temperature tuned to a target entropy, Adam, a replay buffer of
// high-level transitions (the reward is the discounted sum over the H steps of the option).

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "nets.hpp"

namespace iahrl::decision {

struct SacConfig {
  double gamma = 0.99;         // per simulation step
  int64_t horizon_steps = 30;  // H
  bool smdp_bootstrap = true;  // bootstrap with gamma^H (the option lasted H steps), else gamma
  double lr = 3e-4;            // Adam, policy and critic
  double lr_alpha = 3e-4;
  double beta1 = 0.9, beta2 = 0.999, adam_eps = 1e-8;
  int64_t batch = 128;
  int64_t replay = 50000;
  int64_t warmup = 256;  // transitions before the first update
  double tau = 0.005;    // Polyak
  double alpha0 = 0.4;
  double target_entropy_ratio = 0.6;  // of log n
  uint64_t seed = 0;
  Precision precision = Precision::kFloat64;  // the networks' arithmetic (make_agent)
  std::string validate() const;
};

class Adam {
 public:
  Adam() = default;
  Adam(Eigen::Index size, double lr, double b1, double b2, double eps);
  void step(Vector& params, const Vector& grad);
  Vector m, v;
  int64_t t = 0;
  double lr = 0, b1 = 0, b2 = 0, eps = 0;
};

// One high-level transition; observations as one row of an ObsBatch each.
struct Transition {
  std::vector<double> ego, veh, mask, flat;      // of s
  std::vector<double> ego2, veh2, mask2, flat2;  // of s'
  int action = 0;
  double reward = 0;  // sum_{k<H} gamma^k r
  double steps = 0;   // how many simulation steps the option ran (for gamma^steps)
  bool done = false;
};

struct UpdateStats {
  double critic_loss = 0, policy_loss = 0, alpha_loss = 0, alpha = 0, entropy = 0, mean_q = 0;
};

class DiscreteSac {
 public:
  // The nets are the prototypes of the policy and the critic (same structure).
  DiscreteSac(const SacConfig& config, std::unique_ptr<Net> policy, std::unique_ptr<Net> critic,
              int actions);

  // pi(.|s) for one observation (a batch of one).
  Vector probabilities(const ObsBatch& s);
  int act(const ObsBatch& s, bool greedy);  // samples (or argmax) from pi
  // A choice from probabilities `p` already computed for the state (argmax when greedy; one
  // draw of the agent's generator otherwise): act(s, g) == sample(probabilities(s), g).
  int sample(const Vector& p, bool greedy);

  void add(Transition t);
  std::size_t buffer_size() const { return buffer_.size(); }
  bool ready() const {
    return static_cast<int64_t>(buffer_.size()) >= std::max(cfg_.warmup, cfg_.batch);
  }
  UpdateStats update();  // one gradient step on a sampled batch
  UpdateStats update_on(const std::vector<const Transition*>& batch);  // on a given batch
  int64_t updates() const { return updates_; }
  // Environment steps the caller counted (saved with the checkpoint, for resuming a run).
  int64_t env_steps = 0;

  Net& policy() { return *policy_; }
  Net& critic() { return *critic_; }
  Net& target() { return *target_; }
  double alpha() const { return std::exp(log_alpha_); }
  double target_entropy() const { return target_entropy_; }
  const SacConfig& config() const { return cfg_; }

  // Checkpoints: networks, optimisers, temperature, counters and (optionally) the replay buffer,
  // written to a temporary file and renamed (atomic), with a CRC-32 over everything. Loading
  // checks the magic, version, network signatures and the checksum; errors name the file.
  void save(const std::string& path, bool with_replay) const;
  void load(const std::string& path);
  // A policy file: the policy network alone (signature, parameters, CRC-32), for evaluation and
  // for shipping trained policies. load() accepts it too (then only the policy is set).
  void save_policy(const std::string& path) const;

 private:
  ObsBatch batch_of(const std::vector<const Transition*>& ts, bool next) const;

  SacConfig cfg_;
  int n_;
  std::unique_ptr<Net> policy_, critic_, target_;
  Adam policy_opt_, critic_opt_;
  double log_alpha_;
  Adam alpha_opt_;
  double target_entropy_;
  std::vector<Transition> buffer_;
  std::size_t next_ = 0;
  std::mt19937_64 rng_;
  int64_t updates_ = 0;
};

// Monte Carlo targets for one finished episode's transitions, in order: each reward becomes the
// discounted return from its option to the episode's end (G_t = r_t + gamma^steps_t G_t+1) and
// each transition terminal, so the critic's target is that return with no bootstrap.
void to_monte_carlo(std::vector<Transition>& episode, double gamma);

// sum_{j>=from} gamma^(j-from) rewards[j]: an option's reward from `from` steps into it.
double discounted_sum(const std::vector<double>& rewards, std::size_t from, double gamma);

// Intra-option transitions: a finished option (`option`: s, the behaviour, s', done; `rewards`:
// its low-level rewards r_0..r_{k-1}) seen from a later start, the observation `start.obs` taken
// i = start.offset steps into it (0 < i < k). The same behaviour then ran k - i more steps to
// the same s', so each is an SMDP transition of that shorter duration: reward
// sum_{j>=i} gamma^(j-i) r_j, steps k - i, the option's s' and done. Their starts are states the
// behaviour actually ran through, so they are as off-policy as the option's own transition.
struct OptionStart {
  std::size_t offset = 0;
  Transition obs;  // s only
};
std::vector<Transition> intra_option(const Transition& option, const std::vector<double>& rewards,
                                     std::vector<OptionStart> starts, double gamma);

// Helpers for tests and tools: stack rows of observations into a batch.
ObsBatch make_batch(const std::vector<const Transition*>& ts, bool next, int n, int m, int D,
                    int F);

}  // namespace iahrl::decision
