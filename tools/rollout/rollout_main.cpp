// iahrl_rollout: episodes of one task with a scripted or privileged high level on the in-process
// stack (tools/rollout/pipeline.hpp), written as eval::Metrics writes them.
//
//   iahrl_rollout --task four_way --policy oracle --episodes 200 --seed 3000000 --out DIR
//
// Policies: fixed:K (always behaviour K), feasible:K (behaviour K unless the imagination flags it
// infeasible, then the first behaviour it flags feasible, K when none is: a rule that reads only
// the low level's own safety verdict), h_random (a uniformly random behaviour every H steps,
// drawn as decision::RandomPolicy draws), random (every step), oracle (privileged: at every
// decision it saves the whole stack, runs each behaviour k for H steps followed by the
// continuation behaviour until the episode ends or the look-ahead runs out, and commits the best
// branch (a success, soonest; else no collision; else the highest return); each branch is an exact
// re-simulation from the episode's seed, so the committed episode is the run the oracle evaluated).
// file:PATH (a learned high level: the policy network of a checkpoint or policy file, greedy,
// with --kind iahrl|hctrl, --hidden and --clearance as its bringup (decision.clearance); the
// observation is decision::observe's, as decision::AttentionSac builds it from the messages).
// With `--default K --confidence P` the policy's greedy choice is taken only where its
// probability is at least P, behaviour K elsewhere (a policy that leaves the default behaviour
// only where it is sure).
// `--record FILE` writes one CSV row per decision: the observation the high level saw, the choice
// it made, and what the oracle found for every behaviour from that state (its ranking key), so a
// policy can be judged or cloned decision by decision (iahrl_clone_policy). With a policy other
// than the oracle every decision is labelled by re-simulating each behaviour from it (the
// oracle's cost) while the policy's own choice is committed.
// `--explain` prints, for every collision, the vehicle nearest the ego (where, how fast, heading)
// and whether the last decision's predictions had it, then the shares over all collisions.
// `--objective discounted` ranks the branches by the discounted return sum gamma^t r_t instead,
// what the learned high level maximises: how good the best choice under the training objective
// is, with perfect foresight.
// `--future frozen` takes the foresight away: every branch runs, from the decision on, on the
// traffic present at the decision driven without noise (sim::SumoEnv::freeze_traffic: no later
// insertions, no speed noise), and the chosen behaviour is then run on the real traffic. Each
// branch is judged on that one noise-free future, so the gap to the exact oracle (`--future
// exact`, the default) bounds from above what foresight of the random future is worth, and this
// oracle's gain over a constant behaviour bounds from below what the current state allows (a
// planner averaging over sampled futures could do better). Deterministic with ignore_foe_prob 0
// or 1 (the default 1): SUMO draws the other values' ignore decisions at random.
//
// The task's configuration is its bringups' (reference_config: on the junction tasks the
// predictor and imagination settings of bringup/params/junctions.yaml). Task overrides (as the
// bringup's sim parameters): --set spawn_count=N, spawn_radius_m=R,
// ignore_foe_prob=P, sigma=S, impatience=I, inflow_vph=Q, max_steps=T, min_spawn_gap_m=G,
// spawn_speed_max_mps=V, target_speed_mps=V, safe_distance_m=D, collision_margin_m=M and
// collision_margin_growth_mps=G and fallback=stop|longest_safe (the imagination's),
// model=constant_speed|constant_accel|car_following (the predictor's motion model) with
// follow_accel_mps2, follow_decel_mps2, follow_headway_s, follow_min_gap_m (car_following's
// driver), paths=lanes|routes|signals (what the predictor follows the vehicles along,
// perception/README.md); and observe_points=N, a probe of the observation: the high level sees N
// points of each imagined behaviour and predicted vehicle while the imagination plans as before (a
// second predictor with N points feeds only the observation); check_points=N, its converse: the
// imagination checks its behaviours against predictions of N points while the observation keeps the
// predictor's own number; max_vehicles=M, the predictor's number of vehicles (checked and
// observed). Prints one line per episode in the bridge's words and the metrics table; writes
// <out>/<stem>.{json,csv,md}.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <span>
#include <map>
#include <optional>
#include <utility>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "metrics_core.hpp"
#include "observation.hpp"
#include "pipeline.hpp"

namespace {

using iahrl::rollout::Pipeline;
using iahrl::rollout::PipelineConfig;
using iahrl::sim::EndReason;
using iahrl::sim::StepOutcome;
namespace core = iahrl::decision;

[[noreturn]] void usage(const std::string& problem) {
  std::fprintf(
      stderr,
      "iahrl_rollout: %s\n"
      "usage: iahrl_rollout --task TASK --policy "
      "fixed:K|feasible:K|h_random|random|oracle|file:PATH\n"
      "         [--kind iahrl|hctrl (iahrl)] [--hidden N (64)] [--clearance] [--record FILE]\n"
      "         [--default K --confidence P]\n"
      "         [--episodes N (100)] [--seed S (1000000)] [--decision-seed D (1)]\n"
      "         [--horizon H (30)] [--lookahead STEPS (0: to the episode's end)]\n"
      "         [--continue K (0)] [--objective metrics|discounted (metrics)]\n"
      "         [--gamma G (0.99)] [--future exact|frozen (exact)]\n"
      "         [--out DIR] [--stem NAME] [--method NAME]\n"
      "         [--prediction-error] [--set key=value]...\n",
      problem.c_str());
  std::exit(2);
}

struct Options {
  std::string task, policy, out, stem, method, policy_file, kind = "iahrl", record;
  int hidden = 64;
  bool explain = false, prediction_error = false, clearance = false;
  // --default K --confidence P (file policies): the policy's greedy choice when its probability
  // is at least P, else behaviour K (-1: always the greedy choice)
  int64_t default_behaviour = -1;
  double confidence = 0;
  int64_t episodes = 100;
  uint64_t seed = 1000000, decision_seed = 1;
  int64_t horizon = 30, lookahead = 0, fixed = 0, continuation = 0;
  std::string objective = "metrics";
  std::string future = "exact";
  double gamma = 0.99;
  std::map<std::string, std::string> sets;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    auto integer = [&]() -> int64_t {
      const std::string v = value();
      char* end = nullptr;
      const long long n = std::strtoll(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0') usage(a + ": not an integer: " + v);
      return n;
    };
    if (a == "--task") {
      o.task = value();
    } else if (a == "--policy") {
      o.policy = value();
    } else if (a == "--episodes") {
      o.episodes = integer();
    } else if (a == "--seed") {
      o.seed = static_cast<uint64_t>(integer());
    } else if (a == "--decision-seed") {
      o.decision_seed = static_cast<uint64_t>(integer());
    } else if (a == "--horizon") {
      o.horizon = integer();
    } else if (a == "--lookahead") {
      o.lookahead = integer();
    } else if (a == "--objective") {
      o.objective = value();
    } else if (a == "--gamma") {
      o.gamma = std::strtod(value().c_str(), nullptr);
    } else if (a == "--future") {
      o.future = value();
    } else if (a == "--continue") {
      o.continuation = integer();
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--stem") {
      o.stem = value();
    } else if (a == "--method") {
      o.method = value();
    } else if (a == "--kind") {
      o.kind = value();
    } else if (a == "--hidden") {
      o.hidden = static_cast<int>(integer());
    } else if (a == "--clearance") {
      o.clearance = true;
    } else if (a == "--default") {
      o.default_behaviour = integer();
    } else if (a == "--confidence") {
      o.confidence = std::strtod(value().c_str(), nullptr);
    } else if (a == "--explain") {
      o.explain = true;
    } else if (a == "--prediction-error") {
      o.prediction_error = true;
    } else if (a == "--record") {
      o.record = value();
    } else if (a == "--set") {
      const std::string kv = value();
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) usage("--set needs key=value (got " + kv + ")");
      o.sets[kv.substr(0, eq)] = kv.substr(eq + 1);
    } else if (a == "-h" || a == "--help") {
      usage("episodes of a task with a scripted or privileged high level");
    } else {
      usage("unknown argument " + a);
    }
  }
  if (o.task.empty()) usage("--task is required");
  for (const std::string name : {"fixed", "feasible"}) {
    if (o.policy.rfind(name + ":", 0) != 0) continue;
    const std::string k = o.policy.substr(name.size() + 1);
    char* end = nullptr;
    o.fixed = std::strtoll(k.c_str(), &end, 10);
    if (k.empty() || *end != '\0' || o.fixed < 0)
      usage("--policy " + name + ":K needs a behaviour index K >= 0 (got '" + o.policy + "')");
    o.policy = name;
  }
  if (o.policy.rfind("file:", 0) == 0) {
    o.policy_file = o.policy.substr(5);
    if (o.policy_file.empty()) usage("--policy file:PATH needs a path");
    o.policy = "file";
  }
  if (o.policy != "fixed" && o.policy != "feasible" && o.policy != "h_random" &&
      o.policy != "random" && o.policy != "oracle" && o.policy != "file")
    usage("--policy must be fixed:K, feasible:K, h_random, random, oracle or file:PATH (got '" +
          o.policy + "')");
  if (o.kind != "iahrl" && o.kind != "hctrl")
    usage("--kind must be iahrl or hctrl (got '" + o.kind + "')");
  if (o.hidden < 1) usage("--hidden must be >= 1");
  if (o.clearance && o.policy != "file")
    usage("--clearance is the observation of a policy file: only with --policy file:PATH");
  if ((o.default_behaviour >= 0) != (o.confidence > 0) || o.confidence >= 1 ||
      (o.default_behaviour >= 0 && o.policy != "file"))
    usage("--default K and --confidence P (0 < P < 1) go together, with --policy file:PATH");
  if (o.clearance && !o.record.empty())
    usage(
        "--clearance: records hold the plain observation (iahrl_clone_policy reads its layout "
        "from their columns)");
  if (o.explain && (o.policy == "oracle" || !o.record.empty()))
    usage("--explain follows one run of the episode: not with the oracle or --record");
  if (o.prediction_error && (o.policy == "oracle" || !o.record.empty()))
    usage("--prediction-error follows one run of the episode: not with the oracle or --record");
  if (!o.record.empty() && o.policy == "random")
    usage("--record labels high-level decisions: not with --policy random (a choice every step)");
  if (o.episodes <= 0) usage("--episodes must be > 0");
  if (o.horizon < 1) usage("--horizon must be >= 1");
  if (o.lookahead < 0) usage("--lookahead must be >= 0");
  if (o.continuation < 0) usage("--continue must be >= 0");
  if (o.objective != "metrics" && o.objective != "discounted")
    usage("--objective must be metrics or discounted (got '" + o.objective + "')");
  if (!(o.gamma > 0 && o.gamma <= 1)) usage("--gamma must be in (0, 1]");
  if (o.future != "exact" && o.future != "frozen")
    usage("--future must be exact or frozen (got '" + o.future + "')");
  if (o.policy == "feasible" && !o.record.empty())
    usage("--policy feasible:K reads the plans at the decision: not with --record");
  if (o.future == "frozen" && o.policy != "oracle" && o.record.empty())
    usage("--future frozen changes the oracle's branches: only with --policy oracle or --record");
  if (o.method.empty())
    o.method = o.policy == "fixed"      ? "always_" + std::to_string(o.fixed)
               : o.policy == "feasible" ? "feasible_" + std::to_string(o.fixed)
               : o.policy == "file"     ? o.kind
                                        : o.policy;
  if (o.stem.empty()) o.stem = o.task + "_" + o.method;
  return o;
}

void apply(PipelineConfig& c, const std::map<std::string, std::string>& sets) {
  for (const auto& [k, v] : sets) {
    if (k == "paths") {  // the predictor's paths, by name
      if (!iahrl::perception::paths_of(v, c.predictor.paths))
        usage("--set paths: lanes, routes or signals, not " + v);
      continue;
    }
    if (k == "model") {  // the predictor's motion model, by name
      if (!iahrl::perception::model_of(v, c.predictor.model))
        usage("--set model: constant_speed, constant_accel or car_following, not " + v);
      continue;
    }
    if (k == "fallback") {  // the imagination's fallback, by name
      if (!iahrl::imagination::fallback_of(v, c.planner.fallback))
        usage("--set fallback: stop or longest_safe, not " + v);
      continue;
    }
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0') usage("--set " + k + ": not a number: " + v);
    if (k == "spawn_count")
      c.env.task.spawn_count = static_cast<int>(x);
    else if (k == "spawn_radius_m")
      c.env.task.spawn_radius_m = x;
    else if (k == "min_spawn_gap_m")
      c.env.task.min_spawn_gap_m = x;
    else if (k == "spawn_speed_max_mps")
      c.env.task.spawn_speed_max_mps = x;
    else if (k == "target_speed_mps")
      c.env.task.target_speed_mps = x;
    else if (k == "ignore_foe_prob")
      c.env.ignore_foe_prob = x;
    else if (k == "sigma")
      c.env.driver_sigma = x;
    else if (k == "impatience")
      c.env.impatience = x;
    else if (k == "inflow_vph")
      c.env.task.inflow_vph = x;
    else if (k == "max_steps")
      c.env.max_steps = static_cast<int>(x);
    else if (k == "safe_distance_m")  // a box gap below this counts as a collision
      c.env.safe_distance_m = x;
    else if (k == "collision_margin_m")  // the imagination's margin around every footprint
      c.planner.collision_margin_m = x;
    else if (k == "collision_margin_growth_mps")  // ... and its growth per second ahead
      c.planner.collision_margin_growth_mps = x;
    else if (k == "follow_accel_mps2")  // car_following's driver (perception/README.md)
      c.predictor.accel_mps2 = x;
    else if (k == "follow_decel_mps2")
      c.predictor.decel_mps2 = x;
    else if (k == "follow_headway_s")
      c.predictor.headway_s = x;
    else if (k == "follow_min_gap_m")
      c.predictor.min_gap_m = x;
    else if (k == "max_vehicles")  // the predictor's m: checked and observed
      c.predictor.max_vehicles = static_cast<int64_t>(x);
    else if (k == "check_points") {  // a probe: longer collision checks, the same observation
      if (c.observe_points == 0) c.observe_points = c.predictor.points;
      c.predictor.points = static_cast<int64_t>(x);
    } else if (k == "observe_points") {  // a probe: a longer observation, the same plans
      c.observe_points = static_cast<int64_t>(x);
      c.planner.imagined_points = static_cast<int64_t>(x);
    } else
      usage("--set: unknown key " + k);
  }
}

// One high-level choice tried by the oracle: the committed choices replayed from the episode's
// seed, behaviour k for H steps, then the continuation behaviour.
struct Branch {
  uint32_t k = 0;
  std::vector<double> boundary;  // the return at every later decision step the branch reached
  double final_return = 0;       // where the branch's run stopped (end or look-ahead)
  uint64_t final_steps = 0;
  StepOutcome final_outcome;
  bool complete = false;  // ran to the episode's end
  // --objective discounted: the sum of gamma^t r_t from the branch's start, to every later
  // decision step and to where the run stopped.
  std::vector<double> disc_boundary;
  double disc_total = 0;
  // The branch seen from the next decision, when the next choice is the continuation: the same
  // run, one decision later (`gamma_h`: gamma^H).
  Branch shifted(double gamma_h) const {
    Branch b = *this;
    b.boundary.erase(b.boundary.begin());
    const double first = disc_boundary.front();
    b.disc_boundary.clear();
    for (std::size_t i = 1; i < disc_boundary.size(); ++i)
      b.disc_boundary.push_back((disc_boundary[i] - first) / gamma_h);
    b.disc_total = (disc_total - first) / gamma_h;
    return b;
  }
  // The episode ended within the branch's own H steps.
  bool ended() const { return boundary.empty(); }
  // What the oracle maximises, in the paper's metrics: success first (then fewer steps), then no
  // collision, then the return. A branch cut by the look-ahead counts as not yet failed.
  std::pair<int, double> key(double base, bool discounted) const {
    if (discounted) return {0, disc_total};
    if (complete && final_outcome.reason == EndReason::kSuccess)
      return {2, -static_cast<double>(final_steps)};
    if (complete && final_outcome.reason == EndReason::kCollision) return {0, final_return - base};
    return {1, final_return - base};
  }
};

class Runner {
 public:
  explicit Runner(const Options& o) : o_(o), cfg_(iahrl::rollout::reference_config(o.task)) {
    apply(cfg_, o.sets);
    pipe_.emplace(cfg_);
    if ((o.policy == "fixed" || o.policy == "feasible") &&
        o.fixed >= static_cast<int64_t>(pipe_->action_count()))
      usage(o.policy + ":" + std::to_string(o.fixed) + " out of range: the task has " +
            std::to_string(pipe_->action_count()) + " behaviours");
    if (o.continuation >= static_cast<int64_t>(pipe_->action_count()))
      usage("--continue out of range");
    if (o.default_behaviour >= static_cast<int64_t>(pipe_->action_count()))
      usage("--default out of range");
    layout_.actions = static_cast<int>(pipe_->action_count());
    if (cfg_.observe_points > 0) layout_.points = static_cast<int>(cfg_.observe_points);
    layout_.vehicles = static_cast<int>(cfg_.predictor.max_vehicles);
    layout_.clearance = o.clearance;
    if (o.policy == "file") {
      core::SacConfig acting;  // the evaluation graph's arithmetic
      acting.precision = core::kGraphPrecision;
      agent_ = core::make_agent(o.kind, layout_, o.hidden, acting);
      agent_->load(o.policy_file);  // throws with the file named
    }
    if (!o.record.empty()) {
      record_.open(o.record);
      if (!record_) throw std::runtime_error("--record " + o.record + ": cannot be written");
      record_ << "seed,decision,episode_step,chosen,best";
      for (int k = 0; k < layout_.actions; ++k) record_ << ",class_" << k << ",value_" << k;
      const int D = layout_.token_size();
      for (int i = 0; i < layout_.actions * D; ++i) record_ << ",ego_" << i;
      for (int i = 0; i < layout_.vehicles * D; ++i) record_ << ",veh_" << i;
      for (int i = 0; i < layout_.vehicles; ++i) record_ << ",mask_" << i;
      for (int i = 0; i < layout_.flat_size(); ++i) record_ << ",flat_" << i;
      record_ << "\n";
    }
  }

  iahrl::eval::EpisodeRecord episode(uint64_t index) {
    Pipeline& p = *pipe_;
    const uint64_t seed = o_.seed + index;
    if (!p.reset(seed))
      std::fprintf(stderr, "episode %llu: no reference (%s)\n",
                   static_cast<unsigned long long>(index), p.route_message().c_str());
    StepOutcome out;
    double ret = 0;
    uint64_t steps = 0;
    if (o_.policy == "oracle" || record_.is_open()) {
      const uint64_t first = p.first_step();
      std::mt19937_64 rng(o_.decision_seed * 0x9E3779B97F4A7C15ULL + index);
      oracle_episode(seed, first, rng, out, ret, steps);
      p.end_episode_at(first, steps);
    } else {
      const uint32_t n = p.action_count();
      std::mt19937_64 rng(o_.decision_seed * 0x9E3779B97F4A7C15ULL + index);
      uint32_t chosen = 0;
      while (true) {
        const bool decide = p.episode_step() % static_cast<uint64_t>(o_.horizon) == 0;
        if (o_.policy == "random")
          chosen = static_cast<uint32_t>(rng() % n);
        else if (decide)
          chosen = choose(rng, [&] { return observation(); });
        if (decide && o_.explain) remember_decision();
        if (o_.prediction_error) observe_predictions();
        out = p.step(chosen);
        if (out.done) break;
      }
      if (o_.explain && out.reason == EndReason::kCollision) explain(index, out);
      if (o_.prediction_error) score_predictions();
      ret = p.env().episode_return();
      steps = p.env().episode_steps();
    }
    iahrl::eval::EpisodeRecord e;
    e.episode = index;
    e.episode_return = ret;
    e.steps = steps;
    e.reason = out.reason;
    std::printf("episode %llu (seed %llu): %s after %llu steps, return %g\n",
                static_cast<unsigned long long>(index), static_cast<unsigned long long>(seed),
                iahrl::sim::to_string(e.reason), static_cast<unsigned long long>(steps), ret);
    std::fflush(stdout);
    return e;
  }

  uint64_t decisions() const noexcept { return decisions_; }
  // feasible:K: its decisions, and those that left K (K infeasible, another feasible)
  uint64_t rule_decisions() const noexcept { return rule_decisions_; }
  uint64_t rule_deviations() const noexcept { return rule_deviations_; }

  // --explain: what the collisions were (one line each, then the shares).
  std::string explanation() const {
    char b[512];
    const auto share = [&](int n) {
      return collisions_ ? static_cast<double>(n) / collisions_ : 0.0;
    };
    std::snprintf(
        b, sizeof b,
        "%d collisions: %.2f with the ego at a standstill (< 0.5 m/s), %.2f a safe-distance "
        "violation without overlap; the other vehicle ahead %.2f, behind %.2f, beside %.2f; "
        "%.2f among the predictions of the last decision\n",
        collisions_, share(standstill_), share(gap_only_), share(ahead_), share(behind_),
        share(collisions_ - ahead_ - behind_), share(predicted_));
    return b;
  }
  // How often the oracle committed each behaviour (decisions that ended the episode excluded).
  std::string choices() const {
    std::string s;
    for (std::size_t k = 0; k < chosen_.size(); ++k)
      if (chosen_[k] > 0)
        s += " behaviour " + std::to_string(k) + ": " + std::to_string(chosen_[k]);
    return s;
  }
  uint64_t simulated_steps() { return pipe_->env().timing().steps; }

 private:
  // The oracle: at every decision, every behaviour is tried by re-simulating the episode from
  // its seed (exact: an episode is a function of its seed and its choices) and the best branch
  // (Branch::key) is committed. Ties go to the lower index. With --record and another policy, the
  // same branches label the decision and the policy's choice is committed instead.
  void oracle_episode(uint64_t seed, uint64_t first_step, std::mt19937_64& rng, StepOutcome& out,
                      double& ret, uint64_t& steps) {
    const uint32_t n = pipe_->action_count();
    const bool oracle = o_.policy == "oracle";
    const bool frozen = o_.future == "frozen";
    const auto c = static_cast<uint32_t>(o_.continuation);
    std::vector<uint32_t> committed;
    double base = 0;               // the return at the current decision
    std::optional<Branch> cached;  // the continuation's branch, from the previous decision
    while (true) {
      ++decisions_;
      std::vector<Branch> branches;
      std::optional<core::Transition> obs;  // captured by the first branch re-simulated
      for (uint32_t k = 0; k < n; ++k) {
        // (the last behaviour is re-simulated when no branch has captured the observation yet)
        const bool reuse =
            !frozen && k == c && cached && !(needs_observation() && !obs && k + 1 == n);
        branches.push_back(reuse ? cached->shifted(std::pow(o_.gamma, o_.horizon))
                                 : run_branch(seed, first_step, committed, k,
                                              obs || !needs_observation() ? nullptr : &obs));
      }
      uint32_t best = 0;
      std::vector<std::pair<int, double>> keys;
      for (uint32_t k = 0; k < n; ++k) {
        keys.push_back(branches[k].key(base, o_.objective == "discounted"));
        if (keys[k] > keys[best]) best = k;
      }
      const uint32_t z = oracle ? best : choose(rng, [&] { return *obs; });
      if (record_.is_open()) write_record(seed, committed.size(), *obs, z, best, keys);
      if (frozen) {  // the branches saw a frozen future: the choice runs on the real one
        if (commit(seed, first_step, committed, z, out, ret, steps)) return;
        committed.push_back(z);
        ++chosen_[z];
        base = pipe_->env().episode_return();
        continue;
      }
      const Branch& taken = branches[z];
      if (taken.ended()) {
        out = taken.final_outcome;
        ret = taken.final_return;
        steps = taken.final_steps;
        return;
      }
      committed.push_back(z);
      ++chosen_[z];
      base = taken.boundary.front();
      cached.reset();
      if (z == c && taken.complete) cached = taken;
    }
  }

  // The state at the last decision, for --explain.
  void remember_decision() {
    pipe_->behaviours();
    decision_predictions_ = pipe_->predictions();
    decision_step_ = pipe_->episode_step();
  }

  // The vehicle nearest the ego at the collision, where it was and whether the predictions of the
  // last decision had it (and how far off they were at the collision's time).
  void explain(uint64_t index, const StepOutcome& out) {
    const auto& ego = pipe_->env().ego();
    const iahrl::sim::ObjectObservation* other = nullptr;
    double nearest = 0;
    for (const auto& o : pipe_->env().objects()) {
      const double d = std::hypot(o.box.cx - ego.box.cx, o.box.cy - ego.box.cy);
      if (!other || d < nearest) {
        nearest = d;
        other = &o;
      }
    }
    ++collisions_;
    if (ego.kin.speed < 0.5) ++standstill_;
    if (!out.overlap) ++gap_only_;
    if (!other) {
      std::printf("  collision in episode %llu: no other vehicle in view\n",
                  static_cast<unsigned long long>(index));
      return;
    }
    const double c = std::cos(ego.kin.yaw), s = std::sin(ego.kin.yaw);
    const double dx = other->box.cx - ego.box.cx, dy = other->box.cy - ego.box.cy;
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    if (lx > ego.box.length / 2)
      ++ahead_;
    else if (lx < -ego.box.length / 2)
      ++behind_;
    const double heading = std::remainder(other->box.yaw - ego.kin.yaw, 2 * M_PI) * 180 / M_PI;
    const uint64_t since = pipe_->episode_step() - decision_step_;
    std::string predicted = "not among the last decision's predictions";
    for (const auto& pr : decision_predictions_) {
      if (!pr.valid || pr.id != other->id || pr.x.empty()) continue;
      ++predicted_;
      const double t = static_cast<double>(since) * cfg_.env.step_s;
      const std::size_t k = std::min<std::size_t>(
          pr.x.size() - 1, static_cast<std::size_t>(std::lround(t / cfg_.predictor.dt_s)));
      char b[128];
      std::snprintf(b, sizeof b, "predicted %.1f m away from where it was %.1f s later",
                    std::hypot(pr.x[k] - other->box.cx, pr.y[k] - other->box.cy),
                    static_cast<double>(k) * cfg_.predictor.dt_s);
      predicted = b;
      break;
    }
    std::printf(
        "  collision in episode %llu at step %llu (%llu after the decision), %s: ego %.1f m/s; "
        "the other %.1f m/s at (%.1f, %.1f) m in the ego frame, heading %+.0f deg; %s\n",
        static_cast<unsigned long long>(index),
        static_cast<unsigned long long>(pipe_->episode_step()),
        static_cast<unsigned long long>(since), out.overlap ? "overlap" : "gap < safe distance",
        ego.kin.speed, other->speed, lx, ly, heading, predicted.c_str());
  }

  // --prediction-error: the predictions the imagination plans against, every dt_s, kept until
  // the episode ends, and where every vehicle really was at every step.
  void observe_predictions() {
    Pipeline& p = *pipe_;
    const uint64_t t = p.episode_step();
    last_observed_ = t;
    for (const auto& o : p.env().objects()) actual_[o.id][t] = {o.box.cx, o.box.cy, o.speed};
    const auto stride = static_cast<uint64_t>(
        std::max<long>(1, std::lround(cfg_.predictor.dt_s / cfg_.env.step_s)));
    if (t % stride != 0) return;
    p.behaviours();
    for (const auto& pr : p.predictions())
      if (pr.valid) pending_.push_back({t, pr});
  }

  // Each kept prediction against where its vehicle was at the points' times (a vehicle gone by
  // then, having left the network, is not scored; a point past the episode's end is neither
  // scored nor counted gone).
  void score_predictions() {
    const double step_s = cfg_.env.step_s;
    for (const auto& [t, pr] : pending_) {
      const auto track = actual_.find(pr.id);
      if (track == actual_.end()) continue;
      const auto start = track->second.find(t);
      if (start == track->second.end()) continue;
      for (std::size_t i = 1; i < pr.x.size(); ++i) {
        const auto at = t + static_cast<uint64_t>(
                                std::lround(static_cast<double>(i) * cfg_.predictor.dt_s / step_s));
        if (at > last_observed_) break;
        const auto real = track->second.find(at);
        if (i >= errors_.size()) errors_.resize(i + 1);
        PointErrors& e = errors_[i];
        if (real == track->second.end()) {
          ++e.gone;
          continue;
        }
        const double dx = real->second[0] - pr.x[i], dy = real->second[1] - pr.y[i];
        const double c = std::cos(pr.yaw[i]), s = std::sin(pr.yaw[i]);
        e.error.push_back(std::hypot(dx, dy));
        e.along += std::abs(c * dx + s * dy);
        e.ahead += c * dx + s * dy;
        e.across += std::abs(-s * dx + c * dy);
        if (std::abs(real->second[2] - start->second[2]) > 1.0) {
          ++e.speed_changed;
          e.changed_error += e.error.back();
        }
      }
    }
    pending_.clear();
    actual_.clear();
    last_observed_ = 0;
  }

 public:
  // --prediction-error: per point of the predictions, how far the vehicle really was from it.
  std::string prediction_report() const {
    std::string r;
    char b[320];
    const auto& pc = cfg_.predictor;
    std::snprintf(b, sizeof b,
                  "prediction error (model %s, paths %s; m: mean distance, along/across the "
                  "predicted heading, ahead: the mean signed along (> 0: farther than predicted); "
                  "changed: the vehicle's speed changed by > 1 m/s)\n",
                  iahrl::perception::to_string(pc.model), iahrl::perception::to_string(pc.paths));
    r += b;
    for (std::size_t i = 1; i < errors_.size(); ++i) {
      std::vector<double> e = errors_[i].error;
      if (e.empty()) continue;
      std::sort(e.begin(), e.end());
      double sum = 0;
      for (double x : e) sum += x;
      const auto n = static_cast<double>(e.size());
      const PointErrors& pe = errors_[i];
      std::snprintf(
          b, sizeof b,
          "  t %.1f s: %zu points (%llu gone), mean %.2f m, median %.2f, p90 %.2f, along %.2f "
          "(ahead %+.2f), across %.2f; changed %.2f of them, mean %.2f m\n",
          static_cast<double>(i) * pc.dt_s, e.size(), static_cast<unsigned long long>(pe.gone),
          sum / n, e[e.size() / 2], e[static_cast<std::size_t>(0.9 * (n - 1))], pe.along / n,
          pe.ahead / n, pe.across / n, static_cast<double>(pe.speed_changed) / n,
          pe.speed_changed ? pe.changed_error / static_cast<double>(pe.speed_changed) : 0.0);
      r += b;
    }
    return r;
  }

 private:
  bool needs_observation() const { return record_.is_open() || agent_ != nullptr; }

  // The high-level choice of a scripted or learned policy at a decision (fixed, h_random, file);
  // `observe` gives the observation (only the learned policy asks for it).
  template <typename Observe>
  uint32_t choose(std::mt19937_64& rng, Observe&& observe) {
    if (o_.policy == "fixed") return static_cast<uint32_t>(o_.fixed);
    if (o_.policy == "feasible") {
      const auto& b = pipe_->behaviours();
      const auto k = static_cast<std::size_t>(o_.fixed);
      ++rule_decisions_;
      if (b[k].feasible) return static_cast<uint32_t>(k);
      for (std::size_t i = 0; i < b.size(); ++i)
        if (b[i].feasible) {
          ++rule_deviations_;
          return static_cast<uint32_t>(i);
        }
      return static_cast<uint32_t>(k);
    }
    if (o_.policy == "file") {
      const core::Transition obs = observe();
      const auto p = agent_->probabilities(core::batch_of_one(obs, layout_.actions));
      Eigen::Index best = 0;
      p.maxCoeff(&best);
      if (o_.default_behaviour >= 0 && p(best) < o_.confidence)
        return static_cast<uint32_t>(o_.default_behaviour);
      return static_cast<uint32_t>(best);
    }
    return static_cast<uint32_t>(rng() % pipe_->action_count());  // h_random
  }

  // The observation of the pipeline's current step, as decision::AttentionSac would build it.
  core::Transition observation() {
    Pipeline& p = *pipe_;
    const auto& behaviours = p.behaviours();
    std::vector<core::Track> b, v;
    for (const auto& x : behaviours)
      b.push_back({true, x.zeta_x, x.zeta_y, x.zeta_yaw, x.zeta_speed});
    for (const auto& x : p.observed_predictions()) v.push_back({x.valid, x.x, x.y, x.yaw, x.speed});
    const auto& kin = p.env().ego().kin;
    return core::observe(layout_, {kin.x, kin.y, kin.yaw, kin.speed}, b, v);
  }

  void write_record(uint64_t seed, std::size_t decision, const core::Transition& obs, uint32_t z,
                    uint32_t best, const std::vector<std::pair<int, double>>& keys) {
    record_ << seed << ',' << decision << ',' << decision * static_cast<uint64_t>(o_.horizon) << ','
            << z << ',' << best;
    char buf[32];
    for (const auto& [cls, value] : keys) {
      std::snprintf(buf, sizeof buf, "%.9g", value);
      record_ << ',' << cls << ',' << buf;
    }
    for (const auto* part : {&obs.ego, &obs.veh, &obs.mask, &obs.flat})
      for (double x : *part) {
        std::snprintf(buf, sizeof buf, "%.7g", x);
        record_ << ',' << buf;
      }
    record_ << '\n';
  }

  // Resets the pipeline to the episode's start and replays the committed choices, H steps each.
  void replay(uint64_t seed, uint64_t first_step, const std::vector<uint32_t>& committed) {
    Pipeline& p = *pipe_;
    p.reset(seed, first_step);
    for (uint32_t a : committed)
      for (int64_t i = 0; i < o_.horizon; ++i)
        if (p.step(a).done)
          throw std::logic_error(
              "the oracle's replay ended where the committed run did not: "
              "the episode is not reproducible from its seed");
  }

  // --future frozen: behaviour z from the decision for H steps on the real traffic. Returns true
  // when the episode ended there (its outcome, return and steps in out, ret, steps).
  bool commit(uint64_t seed, uint64_t first_step, const std::vector<uint32_t>& committed,
              uint32_t z, StepOutcome& out, double& ret, uint64_t& steps) {
    Pipeline& p = *pipe_;
    replay(seed, first_step, committed);
    for (int64_t i = 0; i < o_.horizon; ++i) {
      out = p.step(z);
      if (out.done) {
        ret = p.env().episode_return();
        steps = p.env().episode_steps();
        return true;
      }
    }
    return false;
  }

  // `obs`: when given, receives the observation at the decision (after the replay).
  Branch run_branch(uint64_t seed, uint64_t first_step, const std::vector<uint32_t>& committed,
                    uint32_t k, std::optional<core::Transition>* obs = nullptr) {
    Pipeline& p = *pipe_;
    replay(seed, first_step, committed);
    const auto h = static_cast<uint64_t>(o_.horizon);
    StepOutcome out;
    if (obs) *obs = observation();
    if (o_.future == "frozen") p.env().freeze_traffic();
    Branch b;
    b.k = k;
    const auto c = static_cast<uint32_t>(o_.continuation);
    const uint64_t start = p.episode_step();
    double discount = 1;
    while (!out.done) {
      const uint64_t in_branch = p.episode_step() - start;
      if (in_branch > 0 && in_branch % h == 0) {
        b.boundary.push_back(p.env().episode_return());
        b.disc_boundary.push_back(b.disc_total);
      }
      if (o_.lookahead > 0 && in_branch >= h + static_cast<uint64_t>(o_.lookahead)) break;
      out = p.step(in_branch < h ? k : c);
      b.disc_total += discount * out.reward;
      discount *= o_.gamma;
    }
    b.complete = out.done;
    b.final_outcome = out;
    b.final_return = p.env().episode_return();
    b.final_steps = p.env().episode_steps();
    return b;
  }

  const Options& o_;
  PipelineConfig cfg_;
  std::optional<Pipeline> pipe_;
  core::ObservationLayout layout_;
  std::unique_ptr<core::DiscreteSac> agent_;
  std::ofstream record_;
  std::vector<iahrl::perception::Prediction> decision_predictions_;
  uint64_t decision_step_ = 0;
  int collisions_ = 0, standstill_ = 0, gap_only_ = 0, ahead_ = 0, behind_ = 0, predicted_ = 0;
  uint64_t decisions_ = 0;
  uint64_t rule_decisions_ = 0, rule_deviations_ = 0;
  std::array<uint64_t, 4> chosen_{};
  struct PointErrors {
    std::vector<double> error;
    double along = 0, ahead = 0, across = 0, changed_error = 0;
    uint64_t gone = 0, speed_changed = 0;
  };
  std::vector<PointErrors> errors_;  // by point index
  std::vector<std::pair<uint64_t, iahrl::perception::Prediction>> pending_;
  std::map<uint64_t, std::map<uint64_t, std::array<double, 3>>> actual_;  // id: step: x, y, v
  uint64_t last_observed_ = 0;  // the last step observe_predictions() saw
};

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    Runner runner(o);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<iahrl::eval::EpisodeRecord> records;
    for (int64_t i = 0; i < o.episodes; ++i)
      records.push_back(runner.episode(static_cast<uint64_t>(i)));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const iahrl::eval::Summary s = iahrl::eval::summarize(o.task, o.method, records);
    if (!o.out.empty()) iahrl::eval::write_results(o.out, o.stem, s, records);
    std::printf("%s%s", iahrl::eval::markdown_header().c_str(),
                iahrl::eval::to_markdown_row(s).c_str());
    std::fprintf(stderr, "%lld episodes in %.1f s (%llu simulated steps, %llu oracle decisions)\n",
                 static_cast<long long>(o.episodes), wall,
                 static_cast<unsigned long long>(runner.simulated_steps()),
                 static_cast<unsigned long long>(runner.decisions()));
    if (o.policy == "oracle")
      std::fprintf(stderr, "oracle committed%s\n", runner.choices().c_str());
    if (o.policy == "feasible")
      std::printf("feasible:%lld left behaviour %lld at %llu of %llu decisions\n",
                  static_cast<long long>(o.fixed), static_cast<long long>(o.fixed),
                  static_cast<unsigned long long>(runner.rule_deviations()),
                  static_cast<unsigned long long>(runner.rule_decisions()));
    if (o.explain) std::printf("%s", runner.explanation().c_str());
    if (o.prediction_error) std::printf("%s", runner.prediction_report().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iahrl_rollout: %s\n", e.what());
    return 1;
  }
  return 0;
}
