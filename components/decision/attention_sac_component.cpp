// decision::AttentionSac: the high level of IAHRL (policy: iahrl, the attention network over
// the imagined behaviours and the predicted vehicles) and of the H-CtRL baseline (policy: hctrl,
// an MLP over the current state of the m vehicles and the ego, no imagination), trained in the
// loop with discrete SAC (Algorithm 1 of the paper): every H steps it picks a behaviour, the
// high-level reward is the discounted sum of the H low-level rewards, one SAC update follows
// each high-level transition. Every step it publishes /decision/behavior (the chosen behaviour
// for the controller, the action probabilities and the attention over the vehicles) and, after
// each update, /decision/stats.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "iahrl/driving/checked.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/step_sync.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/decision_stats.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/step_result.hpp"
#include "nets.hpp"
#include "observation.hpp"
#include "sac.hpp"

namespace decision {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
namespace msg = iahrl_msgs::msg;
namespace core = iahrl::decision;

class AttentionSac {
 public:
  explicit AttentionSac(Context& ctx)
      : ctx_(ctx),
        policy_kind_(ctx.param<std::string>("policy")),
        mode_(ctx.param<std::string>("mode")),
        checkpoint_(ctx.param<std::string>("checkpoint")),
        policy_file_(ctx.param<std::string>("policy_file", "")),
        actions_(static_cast<int>(ctx.param<int64_t>("actions"))),
        vehicles_(static_cast<int>(ctx.param<int64_t>("vehicles", 5))),
        points_(static_cast<int>(ctx.param<int64_t>("points", 6))),
        scale_(ctx.param<double>("position_scale_m", 10.0)),
        checkpoint_every_(ctx.param<int64_t>("checkpoint_every", 500)),
        snapshot_every_(ctx.param<int64_t>("snapshot_every", 0)),
        updates_per_transition_(ctx.param<int64_t>("sac.updates_per_transition", 1)),
        train_steps_(ctx.param<int64_t>("train_steps", 0)),
        resume_(ctx.param<bool>("resume", true)),
        save_replay_(ctx.param<bool>("checkpoint_replay", true)),
        pub_(ctx.publisher<msg::Decision>("/decision/behavior")),
        stats_pub_(ctx.publisher<msg::DecisionStats>("/decision/stats")) {
    if (policy_kind_ != "iahrl" && policy_kind_ != "hctrl")
      throw GraphError("policy must be iahrl or hctrl (got '" + policy_kind_ + "')");
    if (mode_ != "train" && mode_ != "eval")
      throw GraphError("mode must be train or eval (got '" + mode_ + "')");
    if (actions_ < 1 || actions_ > 4) throw GraphError("actions must be in [1, 4]");
    if (vehicles_ < 1 || vehicles_ > 16) throw GraphError("vehicles must be in [1, 16]");
    if (points_ < 1 || points_ > 32) throw GraphError("points must be in [1, 32]");
    if (snapshot_every_ < 0) throw GraphError("snapshot_every must be >= 0 (0: no snapshots)");
    if (snapshot_every_ > 0 && policy_file_.empty())
      throw GraphError("snapshot_every needs policy_file (the snapshots are named after it)");
    if (updates_per_transition_ < 1 || updates_per_transition_ > 64)
      throw GraphError("sac.updates_per_transition must be in [1, 64]");
    core::SacConfig c;
    c.gamma = ctx.param<double>("sac.gamma", c.gamma);
    c.horizon_steps = ctx.param<int64_t>("sac.horizon_steps", c.horizon_steps);
    c.smdp_bootstrap = ctx.param<std::string>("sac.bootstrap", "gamma_h") == "gamma_h";
    const std::string targets = ctx.param<std::string>("sac.targets", "bootstrap");
    if (targets != "bootstrap" && targets != "monte_carlo")
      throw GraphError("sac.targets must be bootstrap or monte_carlo (got '" + targets + "')");
    monte_carlo_ = targets == "monte_carlo";
    c.lr = ctx.param<double>("sac.lr", 3e-5);
    c.lr_alpha = ctx.param<double>("sac.lr_alpha", c.lr);
    c.batch = ctx.param<int64_t>("sac.batch", c.batch);
    c.replay = ctx.param<int64_t>("sac.replay", c.replay);
    c.warmup = ctx.param<int64_t>("sac.warmup", c.warmup);
    c.tau = ctx.param<double>("sac.tau", c.tau);
    c.alpha0 = ctx.param<double>("sac.alpha0", c.alpha0);
    c.target_entropy_ratio = ctx.param<double>("sac.target_entropy_ratio", c.target_entropy_ratio);
    try {
      c.precision = core::parse_precision(ctx.param<std::string>("sac.precision", "float64"));
    } catch (const std::invalid_argument& e) {
      throw GraphError(std::string("sac.") + e.what());
    }
    c.seed = static_cast<uint64_t>(ctx.param<int64_t>("seed", 0));
    const int hidden = static_cast<int>(ctx.param<int64_t>("hidden", 64));
    if (const std::string p = c.validate(); !p.empty()) throw GraphError(p);
    if (ctx.describing()) return;
    sac_ = core::make_agent(policy_kind_, layout(), hidden, c);
    std::error_code ec;
    if (mode_ == "eval" || (resume_ && std::filesystem::exists(checkpoint_, ec))) {
      sac_->load(checkpoint_);  // throws with the file named
      saved_at_ = sac_->updates();
      ctx.log().info("loaded ", checkpoint_, " (", sac_->updates(), " updates, ", sac_->env_steps,
                     " steps, ", sac_->buffer_size(), " transitions)");
    }
    // The four inputs of a step, joined by StepSync (/sim/step keeps up to 1000 samples, as
    // the bridge's writer does).
    iahrl::graph::SubscriptionOptions<msg::StepResult> step_options;
    step_options.qos = iahrl::graph::Qos::ros_default().keep_last(1000);
    sync_.emplace(
        ctx,
        std::array<std::string, 4>{"/imagination/behaviors", "/perception/predictions", "/sim/step",
                                   "/sim/ego"},
        [this](const msg::Behaviors& b, const msg::PredictedObjects& p, const msg::StepResult& r,
               const msg::EgoState& e) {
          behaviors_ = &b;
          predictions_ = &p;
          step_ = &r;
          ego_ = &e;
          act();
          behaviors_ = nullptr;
          predictions_ = nullptr;
          step_ = nullptr;
          ego_ = nullptr;
          return true;
        },
        std::tuple{iahrl::driving::checked<msg::Behaviors>(),
                   iahrl::driving::checked<msg::PredictedObjects>(),
                   iahrl::driving::checked(step_options),
                   iahrl::driving::checked<msg::EgoState>()});
  }

  ~AttentionSac() {
    if (sac_ && mode_ == "train" && sac_->updates() > saved_at_) save();
  }

 private:
  core::ObservationLayout layout() const { return {actions_, vehicles_, points_, scale_}; }

  // The observation of this step: ego behaviours and predicted vehicles in the ego frame.
  core::Transition observe() const {
    std::array<core::Track, 4> behaviours;
    for (int i = 0; i < actions_; ++i) {
      const auto& b = behaviors_->items()[static_cast<std::size_t>(i)];
      const std::size_t n = std::min<std::size_t>(b.imagined_count(), b.imagined_x_m().size());
      behaviours[static_cast<std::size_t>(i)] = {
          true, std::span(b.imagined_x_m()).first(n), std::span(b.imagined_y_m()).first(n),
          std::span(b.imagined_yaw_rad()).first(n), std::span(b.imagined_speed_mps()).first(n)};
    }
    std::array<core::Track, 16> vehicles;
    const std::size_t count = std::min<std::size_t>(
        {predictions_->count(), predictions_->objects().size(), vehicles.size()});
    for (std::size_t j = 0; j < count; ++j) {
      const auto& p = predictions_->objects()[j];
      const std::size_t n = std::min<std::size_t>(p.point_count(), p.x_m().size());
      vehicles[j] = {p.valid() != 0, std::span(p.x_m()).first(n), std::span(p.y_m()).first(n),
                     std::span(p.yaw_rad()).first(n), std::span(p.speed_mps()).first(n)};
    }
    return core::observe(layout(), {ego_->x_m(), ego_->y_m(), ego_->yaw_rad(), ego_->speed_mps()},
                         std::span(behaviours).first(static_cast<std::size_t>(actions_)),
                         std::span(vehicles).first(count));
  }

  void act() {
    if (finished_) return;  // trained: nothing more until the launch ends
    const uint64_t k = ego_->stamp().step();
    // A step published again (the bridge repeats an unacknowledged first start) is acted on once.
    const std::pair<uint64_t, uint64_t> at{ego_->stamp().episode(), k};
    if (last_acted_ == at) return;
    last_acted_ = at;
    if (static_cast<int>(behaviors_->count()) != actions_)
      throw GraphError("/imagination/behaviors has " + std::to_string(behaviors_->count()) +
                       " behaviours, this policy " + std::to_string(actions_) + " actions");
    if (step_->done() && step_->reason() == msg::StepResult_Constants::REASON_ABORTED) {
      // Cut short by the bridge (a peer stopped answering): no SUMO step was taken, so the
      // option in progress ends in no state of the environment; it is dropped, not learnt.
      if (pending_)
        ctx_.log().warn("episode ", step_->stamp().episode(),
                        " aborted: its last option (from step ", pending_->t, ") is not learnt");
      pending_.reset();
      episode_.clear();
      return;
    }
    const core::Transition obs = observe();
    const bool train = mode_ == "train";
    const auto& cfg = sac_->config();
    if (step_->episode_steps() == 0) {  // a new episode
      pending_.reset();
      episode_.clear();
    }
    std::vector<core::Transition> after_publish;  // learnt once this step's decision is out
    if (pending_) {
      const uint64_t j = k - pending_->t - 1;  // reward of step k is for the transition k-1 -> k
      pending_->reward += std::pow(cfg.gamma, static_cast<double>(j)) * step_->reward();
      const uint64_t ran = k - pending_->t;
      if (static_cast<int64_t>(ran) >= cfg.horizon_steps || step_->done()) {
        core::Transition t = std::move(pending_->s);
        t.ego2 = obs.ego;
        t.veh2 = obs.veh;
        t.mask2 = obs.mask;
        t.flat2 = obs.flat;
        t.action = pending_->z;
        t.reward = pending_->reward;
        t.steps = static_cast<double>(ran);
        t.done = step_->done() && step_->reason() != msg::StepResult_Constants::REASON_TIMEOUT;
        pending_.reset();
        // An episode's last step: the bridge starts the next episode without waiting for this
        // step's command, so the decision is published first and the updates follow it (else
        // the controller sees the step superseded while an update runs).
        if (train && !monte_carlo_) {
          if (step_->done())
            after_publish.push_back(std::move(t));
          else
            learn(std::move(t));
        } else if (train) {
          // Monte Carlo targets: the episode's transitions wait for its end, then each carries
          // its discounted return to the end (G_t = r_t + gamma^k_t G_t+1) and no bootstrap.
          episode_.push_back(std::move(t));
          if (step_->done()) {
            core::to_monte_carlo(episode_, cfg.gamma);
            after_publish = std::move(episode_);
            episode_.clear();
          }
        }
      }
    }
    if (step_->done()) last_return_ = step_->episode_return();
    if (train && snapshot_every_ > 0 && sac_->env_steps % snapshot_every_ == 0) snapshot();
    if (train) ++sac_->env_steps;
    // One forward pass per step: the probabilities (and the attention) published with every
    // decision are the ones a new high-level choice samples from.
    const Eigen::VectorXd p = [&] {
      auto timer = forward_stage_.time();
      return sac_->probabilities(core::batch_of_one(obs, actions_));
    }();
    if (!pending_ && !step_->done()) {
      const int z = sac_->sample(p, !train);
      pending_ = Pending{obs, z, k, 0.0};
      ++high_level_steps_;
    }
    const int z = pending_ ? pending_->z : chosen_;
    chosen_ = z;
    // probabilities and attention of this step (for the record and ROS tools)
    auto d = pub_.loan_zeroed();
    d->stamp(behaviors_->stamp());
    d->high_level_step(high_level_steps_);
    d->action_count(static_cast<uint64_t>(actions_));
    d->chosen(static_cast<uint64_t>(z));
    for (int i = 0; i < actions_; ++i) d->probabilities()[static_cast<std::size_t>(i)] = p[i];
    d->vehicle_count(static_cast<uint64_t>(vehicles_));
    for (int i = 0; i < actions_; ++i)
      for (int j = 0; j < vehicles_; ++j)
        d->attention()[static_cast<std::size_t>(i * 16 + j)] = sac_->policy().attention(0, i, j);
    d->behavior(behaviors_->items()[static_cast<std::size_t>(z)]);
    pub_.publish(std::move(d));
    // the updates take milliseconds: the step goes on on another thread meanwhile
    if (!after_publish.empty() && sac_->ready()) ctx_.wake_idle_threads();
    for (core::Transition& t : after_publish) learn(std::move(t));
    if (train && train_steps_ > 0 && sac_->env_steps >= train_steps_ && !finished_) {
      finished_ = true;
      if (snapshot_every_ > 0 && sac_->env_steps % snapshot_every_ == 0) snapshot();
      save();
      ctx_.log().info("trained for ", sac_->env_steps, " steps (", sac_->updates(),
                      " updates): ", checkpoint_);
      ctx_.request_shutdown(0);
    }
  }

  // One transition into the replay buffer, then the updates that follow it.
  void learn(core::Transition t) {
    sac_->add(std::move(t));
    if (!sac_->ready()) return;
    core::UpdateStats st;
    for (int64_t u = 0; u < updates_per_transition_; ++u) {
      auto timer = update_stage_.time();
      st = sac_->update();
    }
    publish_stats(st);
    if (checkpoint_every_ > 0 && sac_->updates() - saved_at_ >= checkpoint_every_) save();
  }

  void publish_stats(const core::UpdateStats& st) {
    auto s = stats_pub_.loan();
    s->stamp(behaviors_->stamp());
    s->updates(static_cast<uint64_t>(sac_->updates()));
    s->critic_loss(st.critic_loss);
    s->policy_loss(st.policy_loss);
    s->alpha(st.alpha);
    s->alpha_loss(st.alpha_loss);
    s->entropy(st.entropy);
    s->mean_q(st.mean_q);
    s->last_episode_return(last_return_);
    stats_pub_.publish(std::move(s));
  }

  void save() {
    const auto t0 = std::chrono::steady_clock::now();
    std::error_code ec;
    const auto dir = std::filesystem::path(checkpoint_).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    sac_->save(checkpoint_, save_replay_);
    if (!policy_file_.empty()) sac_->save_policy(policy_file_);
    saved_at_ = sac_->updates();
    ctx_.log().info("checkpoint ", checkpoint_, " at ", sac_->updates(), " updates, ",
                    sac_->env_steps, " steps (",
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    " s)");
  }

  // The policy as it is after env_steps steps, for learning curves from greedy evaluations:
  // <policy_file minus .policy>_step<N>.policy.
  void snapshot() {
    std::string stem = policy_file_;
    if (stem.size() > 7 && stem.compare(stem.size() - 7, 7, ".policy") == 0)
      stem.resize(stem.size() - 7);
    const std::string file = stem + "_step" + std::to_string(sac_->env_steps) + ".policy";
    std::error_code ec;
    const auto dir = std::filesystem::path(file).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    sac_->save_policy(file);
  }

  struct Pending {
    core::Transition s;
    int z;
    uint64_t t;
    double reward;
  };

  Context& ctx_;
  std::string policy_kind_, mode_, checkpoint_, policy_file_;
  int actions_, vehicles_, points_;
  double scale_;
  int64_t checkpoint_every_, snapshot_every_, updates_per_transition_, train_steps_;
  bool resume_, save_replay_;
  iahrl::graph::Publisher<msg::Decision> pub_;
  iahrl::graph::Publisher<msg::DecisionStats> stats_pub_;
  std::unique_ptr<core::DiscreteSac> sac_;
  bool monte_carlo_ = false;
  std::vector<core::Transition> episode_;  // sac.targets monte_carlo: this episode's transitions
  // Profiled stages (IAHRL_PROFILE_DIR): one SAC update, the per-step forward pass for the
  // published probabilities and attention.
  iahrl::graph::ProfileStage update_stage_ = ctx_.profile_stage("sac.update");
  iahrl::graph::ProfileStage forward_stage_ = ctx_.profile_stage("sac.forward");
  // The step being acted on: set by the StepSync handler for the duration of act() only.
  const msg::Behaviors* behaviors_ = nullptr;
  const msg::PredictedObjects* predictions_ = nullptr;
  const msg::StepResult* step_ = nullptr;
  const msg::EgoState* ego_ = nullptr;
  std::optional<
      iahrl::graph::StepSync<msg::Behaviors, msg::PredictedObjects, msg::StepResult, msg::EgoState>>
      sync_;
  std::optional<Pending> pending_;
  int chosen_ = 0;
  uint64_t high_level_steps_ = 0;
  double last_return_ = 0;
  int64_t saved_at_ = 0;
  bool finished_ = false;
  std::optional<std::pair<uint64_t, uint64_t>> last_acted_;  // (episode, step) acted on last
};

}  // namespace decision

IAHRL_REGISTER_COMPONENT(decision::AttentionSac)
