#pragma once
// One runner for every component (DESIGN.md, "Time and the lockstep protocol", Modes): a step
// core (physics, the channel, the ROSV, a vehicle) behind a port, the seam between the core and
// its transport. Every tick the runner takes the core's inputs from the port, steps the core and
// hands its outputs back to the port; the port decides how inputs arrive and outputs leave:
//   - over DDS in lockstep, receive() waits at the barrier for tick k's samples;
//   - over DDS in realtime, receive() takes whatever is newest (and may skip ticks);
//   - in process (deploy/inprocess_transport.hpp), the ports share memory and never wait:
//     run_in_turn() steps whichever runner has its inputs, so the order of a tick follows from
//     the data alone, as it does between processes.
// Each core's tick is written once, here and in its StepCore; lockstep and inprocess give the
// same records because they are the same code over two transports.
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include "shoal/common/lockstep.hpp"

namespace shoal::lockstep {

// The inputs of one tick as a port hands them over.
template <class Inputs>
struct Received {
  TickIndex k = 0;
  // the last tick this component steps; the runner finishes after it
  bool last = false;
  Inputs inputs;
};

// How a core's inputs reach it and its outputs leave (one per core and transport).
template <class Inputs, class Outputs>
class Port {
 public:
  virtual ~Port() = default;
  // Whether receive(next) would return without waiting. Ports that may wait answer true.
  virtual bool ready(TickIndex next) const = 0;
  // The inputs of tick `next`, or in realtime of the newest complete tick at or after it;
  // nullopt when the run turns out to have ended before `next` (realtime: the channel steps the
  // last tick before the Tick that says it is the last arrives).
  virtual std::optional<Received<Inputs>> receive(TickIndex next) = 0;
  virtual void send(TickIndex k, Outputs outputs) = 0;
  // After the last tick's outputs are out (a realtime port drains what it still holds).
  virtual void finish() {}
};

// What run_in_turn() drives: anything that steps one tick at a time.
class Steppable {
 public:
  virtual ~Steppable() = default;
  virtual bool finished() const = 0;
  // Its next tick's inputs are in (see Port::ready).
  virtual bool ready() const = 0;
  virtual void step_once() = 0;
  // For messages: "physics", "v2", …
  virtual const std::string& name() const = 0;
};

template <class Core>
class Runner final : public Steppable {
 public:
  using Inputs = typename Core::InputType;
  using Outputs = typename Core::OutputType;

  Runner(std::string name, Core& core, Port<Inputs, Outputs>& port)
      : name_(std::move(name)), core_(core), port_(port) {}

  bool finished() const override { return finished_; }
  bool ready() const override { return !finished_ && port_.ready(next_); }

  // One tick: its inputs (waiting for them as the port does), the core's step, its outputs.
  void step_once() override {
    std::optional<Received<Inputs>> received = port_.receive(next_);
    if (received) {
      port_.send(received->k, core_.step(received->k, received->inputs));
      core_.after_send();
      next_ = received->k + 1;
    }
    if (!received || received->last) {
      port_.finish();
      finished_ = true;
    }
  }

  // Steps to the last tick. Returns one past the last tick stepped.
  TickIndex run() {
    while (!finished_) step_once();
    return next_;
  }

  const std::string& name() const override { return name_; }
  // The tick the next step_once() asks for.
  TickIndex next() const { return next_; }

 private:
  std::string name_;
  Core& core_;
  Port<Inputs, Outputs>& port_;
  TickIndex next_ = 0;
  bool finished_ = false;
};

// Steps every runner whose inputs are in, in list order, until all have finished: in one process
// the tick order is whatever the data allows. @throws std::logic_error when none can go on
// (a port that never becomes ready: a bug in a transport, not a runtime condition).
inline void run_in_turn(std::span<Steppable* const> runners) {
  for (;;) {
    bool all_finished = true;
    bool stepped = false;
    for (Steppable* runner : runners) {
      if (runner->finished()) continue;
      all_finished = false;
      if (!runner->ready()) continue;
      runner->step_once();
      stepped = true;
    }
    if (all_finished) return;
    if (!stepped) {
      std::string waiting;
      for (const Steppable* runner : runners) {
        if (runner->finished()) continue;
        if (!waiting.empty()) waiting += ", ";
        waiting += runner->name();
      }
      throw std::logic_error("in-process run stalled: none of " + waiting + " has its inputs");
    }
  }
}

}  // namespace shoal::lockstep
