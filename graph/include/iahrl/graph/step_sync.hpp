#pragma once
// Exact-time synchronisation of lockstep topics, in the manner of message_filters' ExactTime
// policy: a component asks for the samples of topics A, B (, C …) that carry the same StepStamp
// (episode, step) and gets one call per step with all of them.
//
//   sync_.emplace(ctx, std::array<std::string, 2>{"/sim/ego", "/decision/behavior"},
//                 [this](const EgoState& e, const Decision& d) { act(e, d); return true; });
//
// Each sample is kept (copied into slots allocated once) until its partners arrive, at most
// `queue_steps` per topic. When
// a step completes, every older step is dropped (one that some topic never delivered is reported
// with one warning naming the missing topics, at most one warning per episode, the rest counted)
// and the handler runs; returning false keeps the step so that retry() offers it again (for a
// component that also waits for per-episode state, e.g. a route). The first
// step of a newer episode to complete drops every step of older ones and calls on_episode once
// before the handler: an episode's last step still completes when the next episode's first
// samples overtake some of its own (a reader drains its topic before the next reader runs, and
// the bridge publishes a new episode's start right after the last step). Samples of a step at
// or before the last one used are ignored, and so are those of an episode older than the last
// one delivered. A late joiner starts at the first step it
// sees complete. Every Msg has `stamp()` with `episode()` and `step()` (iahrl_msgs' StepStamp).
// Runs on the component's executor (callbacks of one component are never concurrent).

#include <algorithm>
#include <array>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "iahrl/graph/component.hpp"

namespace iahrl::graph {

// The step a sample belongs to, ordered by episode, then step.
struct StepKey {
  uint64_t episode = 0;
  uint64_t step = 0;
  auto operator<=>(const StepKey&) const = default;
};

template <class Msg>
StepKey step_key(const Msg& m) {
  return {m.stamp().episode(), m.stamp().step()};
}

struct StepSyncOptions {
  std::size_t queue_steps = 8;  // >= 1: samples kept per topic while waiting for partners
};

namespace detail {

// The samples of one topic awaiting their partners: `capacity` slots allocated once, so a step
// costs one copy of each sample and no allocation.
template <class Msg>
class StepQueue {
 public:
  explicit StepQueue(std::size_t capacity) : slots_(capacity) {}
  bool contains(const StepKey& k) const { return find(k) != nullptr; }
  const Msg& at(const StepKey& k) const { return find(k)->msg; }
  bool full() const {
    for (const Slot& s : slots_)
      if (!s.key) return false;
    return true;
  }
  // Stores `m` for `k`; the caller makes room first when the queue is full.
  void put(const StepKey& k, const Msg& m) {
    Slot* slot = find(k);
    for (std::size_t i = 0; !slot && i < slots_.size(); ++i)
      if (!slots_[i].key) slot = &slots_[i];
    slot->key = k;
    slot->msg = m;
  }
  void erase(const StepKey& k) {
    if (Slot* s = find(k)) s->key.reset();
  }
  std::optional<StepKey> oldest() const {
    std::optional<StepKey> out;
    for (const Slot& s : slots_)
      if (s.key && (!out || *s.key < *out)) out = s.key;
    return out;
  }

 private:
  struct Slot {
    std::optional<StepKey> key;
    Msg msg;
  };
  const Slot* find(const StepKey& k) const {
    for (const Slot& s : slots_)
      if (s.key && *s.key == k) return &s;
    return nullptr;
  }
  Slot* find(const StepKey& k) {
    return const_cast<Slot*>(static_cast<const StepQueue*>(this)->find(k));
  }
  std::vector<Slot> slots_;
};

}  // namespace detail

template <class... Msgs>
class StepSync {
 public:
  static constexpr std::size_t kTopics = sizeof...(Msgs);
  static_assert(kTopics >= 2, "StepSync joins two topics or more");
  // true: the step was used; false: keep it for retry().
  using Handler = std::function<bool(const Msgs&...)>;

  // Subscribes to `topics` (resolved like any subscription) with `options` per topic.
  StepSync(Context& ctx, std::array<std::string, kTopics> topics, Handler handler,
           std::tuple<SubscriptionOptions<Msgs>...> options = {}, StepSyncOptions sync = {})
      : ctx_(ctx),
        topics_(std::move(topics)),
        handler_(std::move(handler)),
        pending_(detail::StepQueue<Msgs>(std::max<std::size_t>(sync.queue_steps, 1))...) {
    subscribe_all(options, std::index_sequence_for<Msgs...>{});
  }
  StepSync(const StepSync&) = delete;
  StepSync& operator=(const StepSync&) = delete;

  // Called once per new episode, before the first step of it is offered.
  void on_episode(std::function<void(uint64_t episode)> f) { on_episode_ = std::move(f); }

  // Offers again the newest complete step that the handler did not use.
  void retry() {
    if (ready_) deliver(*ready_);
  }

  // Steps dropped without being used (incomplete, or superseded while kept for retry()).
  uint64_t dropped_steps() const noexcept { return dropped_; }

 private:
  template <std::size_t... I>
  void subscribe_all(std::tuple<SubscriptionOptions<Msgs>...>& options, std::index_sequence<I...>) {
    (ctx_.subscribe<Msgs>(
         topics_[I], [this](const Msgs& m) { on_sample<I>(m); }, std::get<I>(options)),
     ...);
  }

  template <std::size_t I>
  void on_sample(const std::tuple_element_t<I, std::tuple<Msgs...>>& m) {
    const StepKey k = step_key(m);
    if (last_used_ && k <= *last_used_) return;     // a step already used, or an older one
    if (episode_ && k.episode < *episode_) return;  // a straggler of an episode that is over
    auto& q = std::get<I>(pending_);
    if (!q.contains(k) && q.full()) drop_step(*q.oldest());
    q.put(k, m);
    if (complete(k)) deliver(k);
  }

  bool complete(const StepKey& k) const {
    return std::apply([&](const auto&... q) { return (q.contains(k) && ...); }, pending_);
  }

  // Step `k` is complete (a dropped step is never kept in ready_): every older step is
  // superseded (dropped, with the warning; those of older episodes too), a new episode is
  // announced, then the handler runs.
  void deliver(const StepKey& k) {
    while (auto oldest = oldest_key()) {
      if (!(*oldest < k)) break;
      drop_step(*oldest);
    }
    if (!episode_ || k.episode > *episode_) {
      episode_ = k.episode;
      if (on_episode_) on_episode_(k.episode);
    }
    const bool used = std::apply([&](const auto&... q) { return handler_(q.at(k)...); }, pending_);
    if (!used) {
      ready_ = k;
      return;
    }
    last_used_ = k;
    ready_.reset();
    erase_step(k);
  }

  std::optional<StepKey> oldest_key() const {
    std::optional<StepKey> out;
    std::apply(
        [&](const auto&... q) {
          (
              [&] {
                const std::optional<StepKey> o = q.oldest();
                if (o && (!out || *o < *out)) out = o;
              }(),
              ...);
        },
        pending_);
    return out;
  }

  void erase_step(const StepKey& k) {
    std::apply([&](auto&... q) { (q.erase(k), ...); }, pending_);
  }

  // Drops step `k`, which will never complete, with one warning per episode naming what is
  // missing.
  void drop_step(const StepKey& k) {
    std::string missing;
    std::size_t i = 0;
    std::apply(
        [&](const auto&... q) {
          ((q.contains(k) ? 0 : (missing += (missing.empty() ? "" : ", ") + topics_[i], 0), ++i),
           ...);
        },
        pending_);
    erase_step(k);
    if (ready_ && *ready_ == k) ready_.reset();
    ++dropped_;
    if (warned_episode_ && *warned_episode_ == k.episode) return;
    warned_episode_ = k.episode;
    if (missing.empty()) {
      ctx_.log().warn("step ", k.step, " of episode ", k.episode,
                      " was complete but never used before a later step (", dropped_,
                      " steps dropped so far)");
    } else {
      ctx_.log().warn("step ", k.step, " of episode ", k.episode, " never completed: nothing on ",
                      missing, " (", dropped_, " steps dropped so far)");
    }
  }

  Context& ctx_;
  std::array<std::string, kTopics> topics_;
  Handler handler_;
  std::function<void(uint64_t)> on_episode_;
  std::tuple<detail::StepQueue<Msgs>...> pending_;
  std::optional<uint64_t> episode_;  // of the newest step delivered
  std::optional<StepKey> last_used_, ready_;
  std::optional<uint64_t> warned_episode_;
  uint64_t dropped_ = 0;
};

}  // namespace iahrl::graph
