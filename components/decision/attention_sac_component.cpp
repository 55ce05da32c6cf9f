// decision::AttentionSac: the high level of IAHRL (policy: iahrl, the attention network over
// the imagined behaviours and the predicted vehicles) and of the H-CtRL baseline (policy: hctrl,
// an MLP over the current state of the m vehicles and the ego, no imagination), trained in the
// loop with discrete SAC (Algorithm 1 of the paper): every H steps it picks a behaviour, the
// high-level reward is the discounted sum of the H low-level rewards, one SAC update follows
// each high-level transition. Every step it publishes /decision/behavior (the chosen behaviour
// for the controller, the action probabilities and the attention over the vehicles) and, after
// each update, /decision/stats.
//
// Roles (`role`), for training spread over containers and hosts (Ape-X's shape):
//   local    acts and learns in one component (the default; everything above).
//   actor    acts with the newest policy it has (/decision/parameters, from the learner) and
//            publishes each high-level transition on /decision/transitions instead of learning.
//   learner  subscribes to nothing of a step: it keeps the replay buffer, runs the updates for
//            each transition that arrives, checkpoints, and publishes the policy's parameters
//            every `publish_every` updates (transient local, so a late or restarted actor gets
//            the newest at once). Lost transitions (gaps in an actor's sequence) are counted and
//            reported; a parameter message of another network, size or checksum is rejected
//            with a warning naming its publisher.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <span>
#include <string>
#include <utility>

#include "iahrl/driving/checked.hpp"
#include "iahrl/graph/atomic_file.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/crc32.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/step_sync.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/decision_stats.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/policy_parameters.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/step_result.hpp"
#include "iahrl_msgs/msg/transition.hpp"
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
        role_(ctx.param<std::string>("role", "local")),
        checkpoint_(ctx.param<std::string>("checkpoint", "")),
        policy_file_(ctx.param<std::string>("policy_file", "")),
        actions_(static_cast<int>(ctx.param<int64_t>("actions"))),
        vehicles_(static_cast<int>(ctx.param<int64_t>("vehicles", 5))),
        points_(static_cast<int>(ctx.param<int64_t>("points", 6))),
        scale_(ctx.param<double>("position_scale_m", 10.0)),
        clearance_(ctx.param<bool>("clearance", false)),
        checkpoint_every_(ctx.param<int64_t>("checkpoint_every", 500)),
        snapshot_every_(ctx.param<int64_t>("snapshot_every", 0)),
        updates_per_transition_(ctx.param<int64_t>("sac.updates_per_transition", 1)),
        intra_option_stride_(ctx.param<int64_t>("sac.intra_option_stride", 5)),
        collision_penalty_(ctx.param<double>("sac.extra_collision_penalty", 0.0)),
        train_steps_(ctx.param<int64_t>("train_steps", 0)),
        resume_(ctx.param<bool>("resume", true)),
        save_replay_(ctx.param<bool>("checkpoint_replay", true)),
        publish_every_(ctx.param<int64_t>("publish_every", 10)),
        transition_depth_(ctx.param<int64_t>("transition_depth", 1000)) {
    if (policy_kind_ != "iahrl" && policy_kind_ != "hctrl")
      throw GraphError("policy must be iahrl or hctrl (got '" + policy_kind_ + "')");
    if (mode_ != "train" && mode_ != "eval")
      throw GraphError("mode must be train or eval (got '" + mode_ + "')");
    if (role_ != "local" && role_ != "actor" && role_ != "learner")
      throw GraphError("role must be local, actor or learner (got '" + role_ + "')");
    if (role_ != "local" && mode_ != "train")
      throw GraphError("role " + role_ + " trains: it needs mode train (evaluate with role local)");
    if (role_ != "actor" && checkpoint_.empty())
      throw GraphError("checkpoint is required (role " + role_ + ": the file it " +
                       (mode_ == "eval" ? "loads" : "trains into") + ")");
    if (publish_every_ < 1) throw GraphError("publish_every must be >= 1 (updates)");
    if (transition_depth_ < 1 || transition_depth_ > 100000)
      throw GraphError("transition_depth must be in [1, 100000]");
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
    if (intra_option_stride_ < 0)
      throw GraphError("sac.intra_option_stride must be >= 0 (0: one transition per option)");
    if (!(collision_penalty_ >= 0 && collision_penalty_ <= 1e6))
      throw GraphError("sac.extra_collision_penalty must be in [0, 1e6] (0: the task's reward)");
    if (intra_option_stride_ > 0 && monte_carlo_)
      throw GraphError(
          "sac.targets monte_carlo chains one transition per option: it needs "
          "sac.intra_option_stride: 0 (the default is 5)");
    c.lr = ctx.param<double>("sac.lr", 3e-5);
    c.lr_alpha = ctx.param<double>("sac.lr_alpha", c.lr);
    c.batch = ctx.param<int64_t>("sac.batch", c.batch);
    c.replay = ctx.param<int64_t>("sac.replay", c.replay);
    c.warmup = ctx.param<int64_t>("sac.warmup", c.warmup);
    c.tau = ctx.param<double>("sac.tau", c.tau);
    c.alpha0 = ctx.param<double>("sac.alpha0", c.alpha0);
    c.target_entropy_ratio = ctx.param<double>("sac.target_entropy_ratio", c.target_entropy_ratio);
    try {
      c.precision = core::parse_precision(
          ctx.param<std::string>("sac.precision", core::precision_name(core::kGraphPrecision)));
    } catch (const std::invalid_argument& e) {
      throw GraphError(std::string("sac.") + e.what());
    }
    c.seed = static_cast<uint64_t>(ctx.param<int64_t>("seed", 0));
    const int hidden = static_cast<int>(ctx.param<int64_t>("hidden", 64));
    if (const std::string p = c.validate(); !p.empty()) throw GraphError(p);
    if (role_ != "local") check_wire_capacity();
    if (role_ == "learner") {
      stats_pub_ = ctx.publisher<msg::DecisionStats>("decision/stats");
      params_pub_ = ctx.publisher<msg::PolicyParameters>("/decision/parameters",
                                                         iahrl::graph::Qos::latched());
      iahrl::graph::SubscriptionOptions<msg::Transition> options;
      options.qos =
          iahrl::graph::Qos::ros_default().keep_last(static_cast<uint32_t>(transition_depth_));
      options.validate = [this](const msg::Transition& t) { return transition_problem(t); };
      ctx.subscribe<msg::Transition>(
          "/decision/transitions",
          [this](const msg::Transition& t, const iahrl::graph::SampleMeta& meta) {
            on_transition(t, meta);
          },
          options);
    } else {
      pub_ = ctx.publisher<msg::Decision>("decision/behavior");
      if (role_ == "local") stats_pub_ = ctx.publisher<msg::DecisionStats>("decision/stats");
    }
    if (role_ == "actor") {
      transitions_pub_ = ctx.publisher<msg::Transition>(
          "/decision/transitions",
          iahrl::graph::Qos::ros_default().keep_last(static_cast<uint32_t>(transition_depth_)));
      iahrl::graph::SubscriptionOptions<msg::PolicyParameters> options;
      options.qos = iahrl::graph::Qos::latched();
      options.validate = [this](const msg::PolicyParameters& p) { return parameters_problem(p); };
      ctx.subscribe<msg::PolicyParameters>(
          "/decision/parameters",
          [this](const msg::PolicyParameters& p, const iahrl::graph::SampleMeta& meta) {
            on_parameters(p, meta);
          },
          options);
    }
    if (ctx.describing()) return;
    sac_ = core::make_agent(policy_kind_, layout(), hidden, c);
    const std::string signature = sac_->policy().signature();
    signature_crc_ = iahrl::graph::crc32_of(std::as_bytes(std::span(signature)));
    if (role_ != "local" &&
        sac_->policy().params().size() > msg::PolicyParameters_Constants::MAX_PARAMETERS)
      throw GraphError("the " + policy_kind_ + " policy has " +
                       std::to_string(sac_->policy().params().size()) +
                       " parameters, more than a PolicyParameters message holds (" +
                       std::to_string(msg::PolicyParameters_Constants::MAX_PARAMETERS) + ")");
    std::error_code ec;
    if (role_ != "actor" &&
        (mode_ == "eval" || (resume_ && std::filesystem::exists(checkpoint_, ec)))) {
      sac_->load(checkpoint_);  // throws with the file named
      saved_at_ = sac_->updates();
      ctx.log().info("loaded ", checkpoint_, " (", sac_->updates(), " updates, ", sac_->env_steps,
                     " steps, ", sac_->buffer_size(), " transitions)");
    }
    if (role_ == "learner") {
      if (saved_at_ > 0 || sac_->env_steps > 0) load_actors();  // the checkpoint's own
      snapshot_at_ = snapshot_every_ > 0 ? sac_->env_steps / snapshot_every_ : 0;
      if (snapshot_every_ > 0 && sac_->env_steps == 0) snapshot(0);  // the untrained policy
      publish_parameters();  // the actors start from the learner's policy, not their own
      return;
    }
    // The four inputs of a step, joined by StepSync (/sim/step keeps up to 1000 samples, as
    // the bridge's writer does).
    iahrl::graph::SubscriptionOptions<msg::StepResult> step_options;
    step_options.qos = iahrl::graph::Qos::ros_default().keep_last(1000);
    sync_.emplace(
        ctx,
        std::array<std::string, 4>{"imagination/behaviors", "perception/predictions", "sim/step",
                                   "sim/ego"},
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
  core::ObservationLayout layout() const {
    return {actions_, vehicles_, points_, scale_, clearance_};
  }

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
      // The reward of step k is for the transition k-1 -> k; kept by index, so a step StepSync
      // dropped leaves a 0 reward and does not shift the others.
      const uint64_t j = k - pending_->t - 1;
      if (pending_->rewards.size() <= j) pending_->rewards.resize(j + 1, 0.0);
      // The reward learnt from: the task's, less the extra collision penalty at a collision (the
      // reported reward, the metrics' return, stays the task's).
      pending_->rewards[j] = step_->reward() - (step_->collision() ? collision_penalty_ : 0.0);
      const uint64_t ran = k - pending_->t;
      if (static_cast<int64_t>(ran) >= cfg.horizon_steps || step_->done()) {
        core::Transition t = std::move(pending_->s);
        t.ego2 = obs.ego;
        t.veh2 = obs.veh;
        t.mask2 = obs.mask;
        t.flat2 = obs.flat;
        t.action = pending_->z;
        t.reward = core::discounted_sum(pending_->rewards, 0, cfg.gamma);
        t.steps = static_cast<double>(ran);
        t.done = step_->done() && step_->reason() != msg::StepResult_Constants::REASON_TIMEOUT;
        std::vector<core::Transition> intra =
            train ? core::intra_option(t, pending_->rewards, std::move(pending_->starts), cfg.gamma)
                  : std::vector<core::Transition>{};
        pending_.reset();
        // An episode's last step: the decision is published first and the updates follow it,
        // so the controller's answer (on which the bridge resets SUMO) is not held up by them.
        if (train && !monte_carlo_) {
          if (step_->done())
            after_publish.push_back(std::move(t));
          else
            deliver(std::move(t));
          // the option's later starts are learnt after the decision is out (the next choice is
          // made by the policy updated on the option's own transition, as without them)
          for (core::Transition& u : intra) after_publish.push_back(std::move(u));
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
    if (train && role_ == "local" && snapshot_every_ > 0 && sac_->env_steps % snapshot_every_ == 0)
      snapshot();
    if (train) ++sac_->env_steps;
    // One forward pass per step: the probabilities (and the attention) published with every
    // decision are the ones a new high-level choice samples from.
    const Eigen::VectorXd p = [&] {
      auto timer = forward_stage_.time();
      return sac_->probabilities(core::batch_of_one(obs, actions_));
    }();
    if (!pending_ && !step_->done()) {
      const int z = sac_->sample(p, !train);
      pending_ = Pending{obs, z, k, {}, {}};
      ++high_level_steps_;
    } else if (pending_ && train && intra_option_stride_ > 0 && !step_->done() &&
               (k - pending_->t) % static_cast<uint64_t>(intra_option_stride_) == 0) {
      pending_->starts.push_back(
          {static_cast<std::size_t>(k - pending_->t), obs});  // a later start of the same option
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
    if (role_ == "local" && !after_publish.empty() && sac_->ready()) ctx_.wake_idle_threads();
    for (core::Transition& t : after_publish) deliver(std::move(t));
    if (train && train_steps_ > 0 && sac_->env_steps >= train_steps_ && !finished_) {
      finished_ = true;
      if (role_ == "actor") {
        ctx_.log().info("acted for ", sac_->env_steps, " steps (", sequence_,
                        " transitions published, ", undelivered_, " with no learner matched)");
        ctx_.request_shutdown(0);
        return;
      }
      if (snapshot_every_ > 0 && sac_->env_steps % snapshot_every_ == 0) snapshot();
      save();
      ctx_.log().info("trained for ", sac_->env_steps, " steps (", sac_->updates(),
                      " updates): ", checkpoint_);
      ctx_.request_shutdown(0);
    }
  }

  // A finished transition: learnt here (local) or sent to the learner (actor).
  void deliver(core::Transition t) {
    if (role_ == "actor")
      publish_transition(t);
    else
      learn(std::move(t), behaviors_->stamp());
  }

  // One transition into the replay buffer, then the updates that follow it.
  void learn(core::Transition t, const msg::StepStamp& stamp) {
    sac_->add(std::move(t));
    if (!sac_->ready()) return;
    core::UpdateStats st;
    for (int64_t u = 0; u < updates_per_transition_; ++u) {
      auto timer = update_stage_.time();
      st = sac_->update();
    }
    publish_stats(st, stamp);
    if (checkpoint_every_ > 0 && sac_->updates() - saved_at_ >= checkpoint_every_) save();
  }

  void publish_stats(const core::UpdateStats& st, const msg::StepStamp& stamp) {
    auto s = stats_pub_.loan();
    s->stamp(stamp);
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

  // --- distributed roles --------------------------------------------------------------------

  // The numbers of one state in each tensor of a Transition message.
  struct Counts {
    std::size_t ego, veh, mask, flat;
  };
  Counts counts() const {
    const auto d = static_cast<std::size_t>(layout().token_size());
    return {static_cast<std::size_t>(actions_) * d, static_cast<std::size_t>(vehicles_) * d,
            static_cast<std::size_t>(vehicles_), static_cast<std::size_t>(layout().flat_size())};
  }

  // The observation must fit the Transition message's arrays (sized for the paper's networks).
  void check_wire_capacity() const {
    const Counts c = counts();
    namespace K = msg::Transition_Constants;
    if (c.ego > K::MAX_EGO || c.veh > K::MAX_VEHICLE || c.mask > K::MAX_MASK ||
        c.flat > K::MAX_FLAT)
      throw GraphError("role " + role_ + ": " + std::to_string(actions_) + " actions, " +
                       std::to_string(vehicles_) + " vehicles and " + std::to_string(points_) +
                       " points do not fit a Transition message (at most " +
                       std::to_string(K::MAX_EGO) + " ego and " + std::to_string(K::MAX_VEHICLE) +
                       " vehicle numbers per state)");
  }

  // actor: one finished transition to the learner. With no learner matched (it is down or not
  // yet discovered) the transition is lost; those are counted and reported.
  void publish_transition(const core::Transition& t) {
    const Counts c = counts();
    auto m = transitions_pub_.loan_zeroed();
    m->stamp(behaviors_->stamp());
    m->serial(sequence_++);
    m->env_steps(static_cast<uint64_t>(sac_->env_steps));
    m->ego_count(c.ego);
    m->vehicle_count(c.veh);
    m->mask_count(c.mask);
    m->flat_count(c.flat);
    const auto put = [](const std::vector<double>& from, auto& to) {
      std::copy_n(from.begin(), std::min(from.size(), to.size()), to.begin());
    };
    put(t.ego, m->ego());
    put(t.veh, m->vehicles());
    put(t.mask, m->mask());
    put(t.flat, m->flat());
    put(t.ego2, m->ego_next());
    put(t.veh2, m->vehicles_next());
    put(t.mask2, m->mask_next());
    put(t.flat2, m->flat_next());
    m->action(static_cast<uint64_t>(t.action));
    m->reward(t.reward);
    m->steps(t.steps);
    m->done(t.done ? 1 : 0);
    if (transitions_pub_.matched_readers() == 0) {
      ++undelivered_;
      const auto now = std::chrono::steady_clock::now();
      if (undelivered_ == 1 || now - undelivered_logged_ > std::chrono::seconds(10)) {
        undelivered_logged_ = now;
        ctx_.log().warn("no learner on /decision/transitions: ", undelivered_,
                        " transitions lost so far (acting on with policy version ", policy_version_,
                        ")");
      }
    }
    transitions_pub_.publish(std::move(m));
  }

  std::optional<std::string> transition_problem(const msg::Transition& t) const {
    const Counts c = counts();
    if (t.ego_count() != c.ego || t.vehicle_count() != c.veh || t.mask_count() != c.mask ||
        t.flat_count() != c.flat)
      return "a transition of another observation layout (" + std::to_string(t.ego_count()) + "/" +
             std::to_string(t.vehicle_count()) + "/" + std::to_string(t.mask_count()) + "/" +
             std::to_string(t.flat_count()) + " numbers, this learner's " + std::to_string(c.ego) +
             "/" + std::to_string(c.veh) + "/" + std::to_string(c.mask) + "/" +
             std::to_string(c.flat) + ")";
    if (t.action() >= static_cast<uint64_t>(actions_))
      return "action " + std::to_string(t.action()) + " of " + std::to_string(actions_);
    if (!(t.steps() >= 1) || !(t.steps() <= 1e6) || !std::isfinite(t.reward()) || t.done() > 1)
      return std::string("a malformed option (steps, reward or done)");
    constexpr uint64_t kMaxCount = uint64_t{1} << 48;  // far beyond any run, far from overflow
    if (t.serial() >= kMaxCount || t.env_steps() >= kMaxCount)
      return "an implausible sequence number or step count (" + std::to_string(t.serial()) + ", " +
             std::to_string(t.env_steps()) + ")";
    const auto finite = [](const auto& values, std::size_t n) {
      return std::all_of(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n),
                         [](double v) { return std::isfinite(v); });
    };
    if (!finite(t.ego(), c.ego) || !finite(t.vehicles(), c.veh) || !finite(t.mask(), c.mask) ||
        !finite(t.flat(), c.flat) || !finite(t.ego_next(), c.ego) ||
        !finite(t.vehicles_next(), c.veh) || !finite(t.mask_next(), c.mask) ||
        !finite(t.flat_next(), c.flat))
      return std::string("a non-finite observation");
    return std::nullopt;
  }

  // learner: one transition from an actor, learnt as a local transition is.
  void on_transition(const msg::Transition& m, const iahrl::graph::SampleMeta& meta) {
    if (finished_) return;
    const std::string actor = iahrl::graph::gid_string(meta.publisher_gid);
    auto [it, met] = actors_.try_emplace(actor);
    Actor& a = it->second;
    if (met) {
      ctx_.log().info("actor ", actor, " joined (its transition ", m.serial(), ")");
      if (baseline_) a = {m.serial(), m.env_steps()};  // see load_actors
    }
    if (m.serial() < a.next) {
      ctx_.log().warn("actor ", actor, ": transition ", m.serial(), " again (expected ", a.next,
                      "), ignored");
      return;
    }
    if (m.serial() > a.next) {
      const uint64_t gap = m.serial() - a.next;
      lost_ += gap;
      ctx_.log().warn("actor ", actor, ": ", gap, " transitions lost (", a.next, " to ",
                      m.serial() - 1, "; ", lost_, " in all)");
    }
    a.next = m.serial() + 1;
    if (m.env_steps() > a.env_steps) {
      sac_->env_steps += static_cast<int64_t>(m.env_steps() - a.env_steps);
      a.env_steps = m.env_steps();
    }
    ++received_;
    const Counts c = counts();
    core::Transition t;
    const auto take = [](const auto& from, std::size_t n) {
      return std::vector<double>(from.begin(), from.begin() + static_cast<std::ptrdiff_t>(n));
    };
    t.ego = take(m.ego(), c.ego);
    t.veh = take(m.vehicles(), c.veh);
    t.mask = take(m.mask(), c.mask);
    t.flat = take(m.flat(), c.flat);
    t.ego2 = take(m.ego_next(), c.ego);
    t.veh2 = take(m.vehicles_next(), c.veh);
    t.mask2 = take(m.mask_next(), c.mask);
    t.flat2 = take(m.flat_next(), c.flat);
    t.action = static_cast<int>(m.action());
    t.reward = m.reward();
    t.steps = m.steps();
    t.done = m.done() != 0;
    last_stamp_ = m.stamp();
    learn(std::move(t), m.stamp());
    if (sac_->updates() - published_at_ >= publish_every_) publish_parameters();
    if (snapshot_every_ > 0 && sac_->env_steps / snapshot_every_ > snapshot_at_) {
      snapshot_at_ = sac_->env_steps / snapshot_every_;
      snapshot(snapshot_at_ * snapshot_every_);
    }
    if (train_steps_ > 0 && sac_->env_steps >= train_steps_) {
      finished_ = true;
      save();
      ctx_.log().info("trained for ", sac_->env_steps, " steps (", sac_->updates(), " updates, ",
                      received_, " transitions from ", actors_.size(), " actors, ", lost_,
                      " lost): ", checkpoint_);
      ctx_.request_shutdown(0);
    }
  }

  // learner: the policy's parameters to every actor.
  void publish_parameters() {
    const Eigen::VectorXd& v = sac_->policy().params();
    auto m = params_pub_.loan();
    m->stamp(last_stamp_);
    m->version(static_cast<uint64_t>(sac_->updates()));
    m->env_steps(static_cast<uint64_t>(sac_->env_steps));
    m->signature_crc32(signature_crc_);
    m->count(static_cast<uint64_t>(v.size()));
    std::copy_n(v.data(), v.size(), m->values().begin());
    m->values_crc32(iahrl::graph::crc32_of(
        std::as_bytes(std::span(v.data(), static_cast<std::size_t>(v.size())))));
    params_pub_.publish(std::move(m));
    published_at_ = sac_->updates();
  }

  std::optional<std::string> parameters_problem(const msg::PolicyParameters& p) const {
    const auto size = static_cast<uint64_t>(sac_->policy().params().size());
    if (p.signature_crc32() != signature_crc_)
      return std::string("parameters of another network (signature CRC-32 differs from ") +
             sac_->policy().signature() + "'s)";
    if (p.count() != size)
      return "the wrong size: " + std::to_string(p.count()) + " values, this policy has " +
             std::to_string(size);
    const auto values = std::as_bytes(std::span(p.values()).first(static_cast<std::size_t>(size)));
    if (iahrl::graph::crc32_of(values) != p.values_crc32())
      return "a bad checksum (version " + std::to_string(p.version()) + ")";
    return std::nullopt;
  }

  // actor: the learner's newest policy, acted on from the next decision.
  void on_parameters(const msg::PolicyParameters& p, const iahrl::graph::SampleMeta& meta) {
    Eigen::VectorXd& v = sac_->policy().params();
    std::copy_n(p.values().begin(), v.size(), v.data());
    const auto version = static_cast<int64_t>(p.version());
    if (const std::string from = iahrl::graph::gid_string(meta.publisher_gid); from != learner_) {
      ctx_.log().info("policy version ", version, " from ", from,
                      learner_.empty() ? "" : " (a new learner)");
      learner_ = from;
    }
    if (policy_version_ >= 0 && version < policy_version_)
      ctx_.log().warn("policy version ", version, " after ", policy_version_,
                      ": the learner restarted from an older checkpoint");
    policy_version_ = version;
    ++policy_updates_;
  }

  // learner: which actor transitions the checkpoint holds, so that a restarted learner counts
  // what it never learnt. <checkpoint>.actors holds two records, this checkpoint's and the one
  // before's, each a line "checkpoint <updates> <env_steps>" and one "gid next_sequence
  // env_steps" line per actor. It is written before the checkpoint, so a learner killed between
  // the two writes resumes from the checkpoint before and still finds its record. A file with no
  // record of the checkpoint loaded (a file from another run) is ignored with a warning, and each
  // actor's first transition then sets where it stands without counting steps or losses.
  std::string actors_file() const { return checkpoint_ + ".actors"; }
  void save_actors() {
    std::string record = "checkpoint " + std::to_string(sac_->updates()) + " " +
                         std::to_string(sac_->env_steps) + "\n";
    for (const auto& [gid, a] : actors_)
      record += gid + " " + std::to_string(a.next) + " " + std::to_string(a.env_steps) + "\n";
    iahrl::graph::write_file_atomic(actors_file(), record + actors_record_);
    actors_record_ = std::move(record);
  }
  void load_actors() {
    std::error_code ec;
    std::string why;
    if (!std::filesystem::exists(actors_file(), ec)) {
      why = "it is missing";
    } else {
      std::istringstream in(iahrl::graph::read_file(actors_file()));
      std::string line;
      bool mine = false, found = false;
      while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string word;
        words >> word;
        if (word == "checkpoint") {
          int64_t updates = -1, steps = -1;
          words >> updates >> steps;
          mine = !found && updates == sac_->updates() && steps == sac_->env_steps;
          found = found || mine;
          if (mine) actors_record_ = line + "\n";
          continue;
        }
        Actor a;
        if (mine && (words >> a.next >> a.env_steps)) {
          actors_[word] = a;
          actors_record_ += line + "\n";
        }
      }
      if (found) return;
      why = "it does not belong to this checkpoint";
    }
    ctx_.log().warn(actors_file(), ": ", why,
                    "; each actor's next transition is taken as where "
                    "it stands (its steps and losses since the checkpoint are not counted)");
    baseline_ = true;
  }

  void save() {
    const auto t0 = std::chrono::steady_clock::now();
    std::error_code ec;
    const auto dir = std::filesystem::path(checkpoint_).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    if (role_ == "learner") save_actors();  // first: see load_actors
    sac_->save(checkpoint_, save_replay_);
    if (!policy_file_.empty()) sac_->save_policy(policy_file_);
    saved_at_ = sac_->updates();
    ctx_.log().info("checkpoint ", checkpoint_, " at ", sac_->updates(), " updates, ",
                    sac_->env_steps, " steps (",
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    " s)",
                    role_ == "learner" ? "; " + std::to_string(received_) + " transitions from " +
                                             std::to_string(actors_.size()) + " actors, " +
                                             std::to_string(lost_) + " lost"
                                       : std::string());
  }

  // The policy as it is after env_steps steps, for learning curves from greedy evaluations:
  // <policy_file minus .policy>_step<N>.policy.
  void snapshot(int64_t steps = -1) {
    if (steps < 0) steps = sac_->env_steps;
    std::string stem = policy_file_;
    if (stem.size() > 7 && stem.compare(stem.size() - 7, 7, ".policy") == 0)
      stem.resize(stem.size() - 7);
    const std::string file = stem + "_step" + std::to_string(steps) + ".policy";
    std::error_code ec;
    const auto dir = std::filesystem::path(file).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    sac_->save_policy(file);
  }

  struct Pending {
    core::Transition s;
    int z;
    uint64_t t;
    std::vector<double> rewards;  // the option's low-level rewards so far
    // sac.intra_option_stride: its later starts (steps into the option, the observation there)
    std::vector<core::OptionStart> starts;
  };

  struct Actor {             // learner: what it has had of one actor (by the actor's writer GID)
    uint64_t next = 0;       // the sequence number expected next
    uint64_t env_steps = 0;  // the actor's environment steps at its newest transition
  };

  Context& ctx_;
  std::string policy_kind_, mode_, role_, checkpoint_, policy_file_;
  int actions_, vehicles_, points_;
  double scale_;
  bool clearance_;  // the tokens carry their clearance (ObservationLayout::clearance)
  int64_t checkpoint_every_, snapshot_every_, updates_per_transition_, intra_option_stride_;
  double collision_penalty_;  // sac.extra_collision_penalty
  int64_t train_steps_;
  bool resume_, save_replay_;
  int64_t publish_every_, transition_depth_;
  iahrl::graph::Publisher<msg::Decision> pub_;
  iahrl::graph::Publisher<msg::DecisionStats> stats_pub_;
  iahrl::graph::Publisher<msg::Transition> transitions_pub_;   // actor
  iahrl::graph::Publisher<msg::PolicyParameters> params_pub_;  // learner
  uint64_t signature_crc_ = 0;
  // actor
  uint64_t sequence_ = 0, undelivered_ = 0, policy_updates_ = 0;
  int64_t policy_version_ = -1;  // of the newest parameters taken (-1: none yet)
  std::string learner_;          // the GID of their publisher
  std::chrono::steady_clock::time_point undelivered_logged_{};
  // learner
  std::map<std::string, Actor> actors_;
  bool baseline_ = false;      // resumed without a matching <checkpoint>.actors (load_actors)
  std::string actors_record_;  // the last checkpoint's record in <checkpoint>.actors
  uint64_t received_ = 0, lost_ = 0;
  int64_t published_at_ = 0, snapshot_at_ = 0;
  msg::StepStamp last_stamp_{};  // of the newest transition learnt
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
