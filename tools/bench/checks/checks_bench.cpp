// What the driving stack's arrival checks (iahrl/driving/checks.hpp, run on every sample a
// subscription takes) cost, against copying the same sample once (std::memcpy of the plain
// type: the least a reader that does not read in place would pay). Every sample is filled to
// capacity with finite values, so each check walks all of it and passes (exit status 1 if one
// does not): the worst case. Then one lockstep step of the four-way task as the stack checks it
// (ego x4 readers, objects, predictions x2, behaviours, decision, step result x2, command) at its
// capacity and at the counts the task shows (12 vehicles, 8 predicted, 2 behaviours). One core,
// no DDS.
//
//   iahrl_bench_checks [--iterations N]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "iahrl/driving/checks.hpp"

namespace msg = iahrl_msgs::msg;
using Clock = std::chrono::steady_clock;

namespace {

volatile uint64_t g_sink = 0;  // keeps the timed work from being optimised away

template <class Fn>
double ns_per_call(long iterations, Fn&& fn) {
  for (long i = 0; i < iterations / 10 + 1; ++i) fn();  // warm
  const auto t0 = Clock::now();
  for (long i = 0; i < iterations; ++i) fn();
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() /
         static_cast<double>(iterations);
}

struct Cost {
  double check_ns = 0, copy_ns = 0;
};

template <class T>
Cost measure(const char* name, const T& sample, long iterations) {
  if (auto p = iahrl::driving::check(sample)) {
    std::fprintf(stderr, "%s: the filled sample fails its check: %s\n", name, p->c_str());
    std::exit(1);
  }
  auto copy = std::make_unique<T>();
  Cost c;
  c.check_ns =
      ns_per_call(iterations, [&] { g_sink = g_sink + (iahrl::driving::check(sample) ? 1u : 0u); });
  c.copy_ns = ns_per_call(iterations, [&] {
    std::memcpy(static_cast<void*>(copy.get()), static_cast<const void*>(&sample), sizeof(T));
    asm volatile("" ::: "memory");  // every copy happens: none is merged with the next
    g_sink = g_sink + reinterpret_cast<const unsigned char*>(copy.get())[sizeof(T) / 2];
  });
  std::printf("| %-28s | %9zu | %10.1f | %10.1f | %6.2f |\n", name, sizeof(T), c.check_ns,
              c.copy_ns, c.check_ns / c.copy_ns);
  return c;
}

struct Samples {
  std::unique_ptr<msg::EgoState> ego = std::make_unique<msg::EgoState>();
  std::unique_ptr<msg::ObjectArray> objects = std::make_unique<msg::ObjectArray>();
  std::unique_ptr<msg::PredictedObjects> predictions = std::make_unique<msg::PredictedObjects>();
  std::unique_ptr<msg::Behaviors> behaviors = std::make_unique<msg::Behaviors>();
  std::unique_ptr<msg::Decision> decision = std::make_unique<msg::Decision>();
  std::unique_ptr<msg::StepResult> step = std::make_unique<msg::StepResult>();
  std::unique_ptr<msg::ControlCommand> command = std::make_unique<msg::ControlCommand>();
  std::unique_ptr<msg::ReferencePath> reference = std::make_unique<msg::ReferencePath>();

  // `vehicles` objects, `predicted` of them predicted, `actions` behaviours; every array full.
  Samples(uint64_t vehicles, uint64_t predicted, uint64_t actions) {
    ego->length_m(4.5);
    ego->width_m(1.8);
    ego->wheelbase_m(2.7);
    objects->count(vehicles);
    predictions->count(predicted);
    for (uint64_t i = 0; i < predicted; ++i)
      predictions->objects()[i].point_count(msg::PredictedTrajectory_Constants::MAX_POINTS);
    behaviors->count(actions);
    for (uint64_t i = 0; i < actions; ++i) fill(behaviors->items()[i]);
    fill(decision->behavior());
    reference->point_count(msg::ReferencePath_Constants::CAPACITY);
  }
  static void fill(msg::Behavior& b) {
    b.point_count(msg::Behavior_Constants::MAX_TRAJECTORY_POINTS);
    b.imagined_count(msg::Behavior_Constants::MAX_IMAGINED_POINTS);
  }
};

void step_cost(const char* what, const Samples& s, long iterations) {
  std::printf("\n%s\n\n", what);
  std::printf("| %-28s | %9s | %10s | %10s | %6s |\n", "sample", "bytes", "check ns", "copy ns",
              "ratio");
  std::printf("|%s|%s|%s|%s|%s|\n", std::string(30, '-').c_str(), std::string(11, '-').c_str(),
              std::string(12, '-').c_str(), std::string(12, '-').c_str(),
              std::string(8, '-').c_str());
  Cost step;
  auto add = [&](const Cost& c, int readers) {
    step.check_ns += readers * c.check_ns;
    step.copy_ns += readers * c.copy_ns;
  };
  add(measure("EgoState", *s.ego, iterations), 4);
  add(measure("ObjectArray", *s.objects, iterations), 1);
  add(measure("PredictedObjects", *s.predictions, iterations), 2);
  add(measure("Behaviors", *s.behaviors, iterations), 1);
  add(measure("Decision", *s.decision, iterations), 1);
  add(measure("StepResult", *s.step, iterations), 2);
  add(measure("ControlCommand", *s.command, iterations), 1);
  measure("ReferencePath (once a route)", *s.reference, iterations);
  std::printf("| %-28s | %9s | %10.1f | %10.1f | %6.2f |\n", "one lockstep step (12 takes)", "",
              step.check_ns, step.copy_ns, step.check_ns / step.copy_ns);
}

}  // namespace

int main(int argc, char** argv) {
  long iterations = 200000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--iterations" && i + 1 < argc) {
      iterations = std::atol(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: iahrl_bench_checks [--iterations N]\n");
      return 2;
    }
  }
  if (iterations < 1) {
    std::fprintf(stderr, "--iterations must be >= 1\n");
    return 2;
  }
  step_cost("At capacity (64 vehicles, 16 predicted, 4 behaviours: every array walked)",
            Samples(msg::ObjectArray_Constants::CAPACITY, msg::PredictedObjects_Constants::CAPACITY,
                    msg::Behaviors_Constants::CAPACITY),
            iterations);
  step_cost("Four-way task counts (12 vehicles, 8 predicted, 2 behaviours)", Samples(12, 8, 2),
            iterations);
  return 0;
}
