// The one runner and run_in_turn: a tick's order follows from which inputs are in, whatever the
// order the runners are listed in; a transport that never delivers is a clear error.
#include "shoal/common/runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace shoal::lockstep {
namespace {

class RunnerTest : public test::ShoalTest {};

// A loop like physics → agent → physics: the plant's step k takes the controller's output of
// tick k − 1 and returns its state at k; the controller's step k takes that state.
struct Plant final : StepCore<std::optional<int>, int> {
  int state = 1;
  std::vector<std::string>* log = nullptr;
  int step(TickIndex k, const std::optional<int>& command) override {
    if (command) state += *command;
    log->push_back("plant " + std::to_string(k));
    return state;
  }
  void after_send() override { log->push_back("plant after_send"); }
};

struct Controller final : StepCore<int, int> {
  std::vector<std::string>* log = nullptr;
  int step(TickIndex k, const int& state) override {
    log->push_back("controller " + std::to_string(k));
    return 10 * state;
  }
};

// What is in flight between the two, by tick.
struct Wire {
  std::map<TickIndex, int> states, commands;
  TickIndex last = 3;  // the controller's last tick; the plant steps once more
  int finished = 0;
};

struct PlantPort final : Port<std::optional<int>, int> {
  explicit PlantPort(Wire& w) : wire(w) {}
  bool ready(TickIndex next) const override { return next == 0 || wire.commands.contains(next - 1); }
  std::optional<Received<std::optional<int>>> receive(TickIndex next) override {
    Received<std::optional<int>> r{.k = next, .last = next == wire.last + 1, .inputs = std::nullopt};
    if (next > 0) r.inputs = wire.commands.at(next - 1);
    return r;
  }
  void send(TickIndex k, int state) override {
    if (k <= wire.last) wire.states[k] = state;
  }
  void finish() override { ++wire.finished; }
  Wire& wire;
};

struct ControllerPort final : Port<int, int> {
  explicit ControllerPort(Wire& w) : wire(w) {}
  bool ready(TickIndex k) const override { return wire.states.contains(k); }
  std::optional<Received<int>> receive(TickIndex k) override {
    return Received<int>{.k = k, .last = k == wire.last, .inputs = wire.states.at(k)};
  }
  void send(TickIndex k, int command) override { wire.commands[k] = command; }
  void finish() override { ++wire.finished; }
  Wire& wire;
};

TEST_F(RunnerTest, InTurnFollowsTheDataWhateverTheListOrder) {
  for (const bool plant_first : {true, false}) {
    SCOPED_TRACE(plant_first ? "plant listed first" : "controller listed first");
    std::vector<std::string> log;
    Wire wire;
    Plant plant;
    plant.log = &log;
    Controller controller;
    controller.log = &log;
    PlantPort plant_port(wire);
    ControllerPort controller_port(wire);
    Runner<Plant> plant_runner("plant", plant, plant_port);
    Runner<Controller> controller_runner("controller", controller, controller_port);
    std::vector<Steppable*> runners{&plant_runner, &controller_runner};
    if (!plant_first) std::reverse(runners.begin(), runners.end());
    run_in_turn(runners);

    EXPECT_EQ(log, (std::vector<std::string>{"plant 0", "plant after_send", "controller 0", "plant 1",
                                             "plant after_send", "controller 1", "plant 2", "plant after_send",
                                             "controller 2", "plant 3", "plant after_send", "controller 3",
                                             "plant 4", "plant after_send"}));
    // state 1 → 1 + 10 → 11 + 110 → …: each command is the state of its own tick times ten.
    EXPECT_EQ(wire.states, (std::map<TickIndex, int>{{0, 1}, {1, 11}, {2, 121}, {3, 1331}}));
    EXPECT_EQ(plant.state, 14641);
    EXPECT_EQ(wire.finished, 2);
    EXPECT_TRUE(plant_runner.finished());
    EXPECT_EQ(plant_runner.next(), 5u);
    EXPECT_EQ(controller_runner.next(), 4u);
  }
}

TEST_F(RunnerTest, RunStepsToTheLastTickAndFinishesOnce) {
  std::vector<std::string> log;
  Wire wire;
  Controller controller;
  controller.log = &log;
  for (TickIndex k = 0; k <= wire.last; ++k) wire.states[k] = static_cast<int>(k);
  ControllerPort port(wire);
  Runner<Controller> runner("controller", controller, port);
  EXPECT_EQ(runner.run(), 4u);
  EXPECT_EQ(wire.commands, (std::map<TickIndex, int>{{0, 0}, {1, 10}, {2, 20}, {3, 30}}));
  EXPECT_EQ(wire.finished, 1);
  EXPECT_FALSE(runner.ready());
}

// A realtime port may learn only after a step that it was the last (the channel steps a tick
// ahead of the Tick that says so): it answers nullopt and the runner finishes without a step.
TEST_F(RunnerTest, APortThatSaysTheRunHasEndedFinishesTheRunner) {
  struct EndsAfterTwo final : Port<int, int> {
    bool ready(TickIndex) const override { return true; }
    std::optional<Received<int>> receive(TickIndex k) override {
      if (k == 2) return std::nullopt;
      return Received<int>{.k = k, .last = false, .inputs = 1};
    }
    void send(TickIndex k, int) override { sent.push_back(k); }
    void finish() override { ++finished; }
    std::vector<TickIndex> sent;
    int finished = 0;
  } port;
  std::vector<std::string> log;
  Controller controller;
  controller.log = &log;
  Runner<Controller> runner("comms", controller, port);
  EXPECT_EQ(runner.run(), 2u);
  EXPECT_EQ(port.sent, (std::vector<TickIndex>{0, 1}));
  EXPECT_EQ(port.finished, 1);
  EXPECT_EQ(log, (std::vector<std::string>{"controller 0", "controller 1"}));
}

TEST_F(RunnerTest, InTurnNamesWhoWaitsWhenNothingCanGoOn) {
  std::vector<std::string> log;
  Wire wire;
  Controller controller;
  controller.log = &log;
  ControllerPort port(wire);  // no plant: no state ever comes
  Runner<Controller> runner("v3", controller, port);
  std::vector<Steppable*> runners{&runner};
  try {
    run_in_turn(runners);
    FAIL() << "a runner whose inputs never come must stop the run";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "in-process run stalled: none of v3 has its inputs");
  }
  EXPECT_TRUE(log.empty());
}

}  // namespace
}  // namespace shoal::lockstep
