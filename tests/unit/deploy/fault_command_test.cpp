// `shoal fault` as a user runs it (the built binary): a bad command line is refused with exit
// 2 naming the option before anything is sent; with no swarm it gives up within --timeout;
// against a stand-in channel in this process (a FaultCommand reader and a FaultEvent writer on
// a domain of its own) it sends exactly the command the real shoal-comms accepts and reports
// the answer with the right exit code.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/domain_allocator.hpp"
#include "shoal/deploy/launcher_state.hpp"
#include "test_support.hpp"

namespace {

using namespace std::chrono_literals;
using shoal::test::Child;
using shoal::test::ShoalTest;
using shoal::test::TempDir;
using shoal::test::eventually;
namespace dds = shoal::dds;

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// A running `shoal fault RUN_DIR args...`.
class ShoalFault {
 public:
  ShoalFault(const TempDir& scratch, const std::filesystem::path& run_dir,
             const std::vector<std::string>& args)
      : output_(scratch.path() / ("shoal-fault-" + std::to_string(counter_++) + ".txt")),
        child_(argv(run_dir, args), output_) {}

  bool running() { return !status_ && !(status_ = child_.wait(0ms)); }

  // Waits (bounded) for the exit; exit code -1 when it outlived the bound.
  Result finish(std::chrono::milliseconds timeout = 20s) {
    if (!status_) status_ = child_.wait(timeout);
    Result result;
    if (status_) result.exit_code = WIFEXITED(*status_) ? WEXITSTATUS(*status_) : 128 + WTERMSIG(*status_);
    result.output = shoal::test::read_file(output_);
    return result;
  }

 private:
  static std::vector<std::string> argv(const std::filesystem::path& run_dir,
                                       const std::vector<std::string>& args) {
    std::vector<std::string> out{(shoal::test::binary_dir() / "bin" / "shoal").string(), "fault",
                                 run_dir.string()};
    out.insert(out.end(), args.begin(), args.end());
    return out;
  }
  static inline int counter_ = 0;
  std::filesystem::path output_;
  Child child_;
  std::optional<int> status_;
};

Result run_fault(const TempDir& scratch, const std::filesystem::path& run_dir,
                 const std::vector<std::string>& args) {
  return ShoalFault(scratch, run_dir, args).finish();
}

// ---- the command line ----------------------------------------------------------------------

class FaultCommandLineTest : public ShoalTest {
 protected:
  TempDir dir_;
  // No launcher.json and no swarm: whatever passes validation would fail later with exit 1.
  std::filesystem::path run_dir_ = dir_.path();
};

struct BadLine {
  std::vector<std::string> args;
  std::string names;  // what the message must contain
};

TEST_F(FaultCommandLineTest, EachBadInputExitsTwoNamingTheOption) {
  const std::vector<BadLine> cases{
      {{"cut", "--from", "v0", "--to", "v4", "--vehicles", "4"}, "--to v4: not a node"},
      {{"cut", "--from", "x1", "--to", "v0", "--vehicles", "4"}, "--from x1: not a node"},
      {{"cut", "--from", "v1", "--to", "v1", "--vehicles", "4"}, "--to v1"},
      {{"cut", "--from", "v0", "--vehicles", "4"}, "--to"},
      {{"cut", "--from", "v0", "--to", "v1", "--for", "-1", "--vehicles", "4"}, "--for -1"},
      {{"cut", "--from", "v0", "--to", "v1", "--for", "0", "--vehicles", "4"}, "--for 0"},
      {{"silence", "--node", "v7", "--vehicles", "4"}, "--node v7: not a node"},
      {{"loss", "--value", "1.5", "--vehicles", "4"}, "--value 1.5"},
      {{"loss", "--value", "-0.1", "--vehicles", "4"}, "--value -0.1"},
      {{"loss", "--value", "0.5", "--from", "v0", "--vehicles", "4"}, "--to: --from and --to go together"},
      {{"latency", "--value", "-2", "--vehicles", "4"}, "--value -2"},
      {{"latency", "--value", "1", "--for", "-5", "--vehicles", "4"}, "--for -5"},
      {{"partition", "--group", "rosv,v0", "--vehicles", "4"}, "--group"},
      {{"partition", "--group", "rosv,v0", "--group", "v0,v1", "--vehicles", "4"}, "--group v0"},
      {{"partition", "--group", "rosv,v9", "--group", "v1", "--vehicles", "4"}, "--group v9"},
      {{"clear", "--id", "0", "--vehicles", "4"}, "--id"},
      {{"sensor", "--node", "v0", "--sensor", "usbl", "--mode", "off", "--vehicles", "4"}, "--sensor usbl: not a sensor of v0"},
      {{"sensor", "--node", "rosv", "--sensor", "dvl", "--mode", "off", "--vehicles", "4"}, "--sensor dvl: not a sensor of rosv"},
      {{"sensor", "--node", "v0", "--sensor", "sonar", "--mode", "off", "--vehicles", "4"}, "--sensor sonar"},
      {{"sensor", "--node", "v0", "--sensor", "dvl", "--mode", "broken", "--vehicles", "4"}, "--mode broken"},
      {{"sensor", "--node", "v5", "--sensor", "dvl", "--mode", "off", "--vehicles", "4"}, "--node v5: not a node"},
      {{"silence", "--node", "v0"}, "--vehicles"},  // no scenario in the run dir
      {{"silence", "--node", "v0", "--vehicles", "0"}, "--vehicles 0"},
      {{"silence", "--node", "v0", "--vehicles", "4", "--timeout", "0"}, "--timeout"},
      {{"explode", "--vehicles", "4"}, "subcommand"},  // CLI11: "A subcommand is required"
  };
  for (const auto& bad : cases) {
    const Result result = run_fault(dir_, run_dir_, bad.args);
    std::string line;
    for (const auto& arg : bad.args) line += " " + arg;
    EXPECT_EQ(result.exit_code, 2) << line << "\n" << result.output;
    EXPECT_NE(result.output.find(bad.names), std::string::npos)
        << line << ": message does not name '" << bad.names << "':\n" << result.output;
  }
  // Nothing was sent, so no fault id was taken.
  EXPECT_FALSE(std::filesystem::exists(run_dir_ / "fault_ids"));
}

TEST_F(FaultCommandLineTest, NodesAreCheckedAgainstTheRunsScenario) {
  dir_.write("scenario.yaml", "name: fault-test\nvehicles: {count: 4}\n");  // rosv, v0..v3
  const Result unknown = run_fault(dir_, run_dir_, {"silence", "--node", "v4"});
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("--node v4: not a node of this swarm (rosv, v0..v3)"), std::string::npos)
      << unknown.output;
  const Result disagrees = run_fault(dir_, run_dir_, {"silence", "--node", "v0", "--vehicles", "3"});
  EXPECT_EQ(disagrees.exit_code, 2) << disagrees.output;
  EXPECT_NE(disagrees.output.find("--vehicles 3"), std::string::npos) << disagrees.output;
  // A known node passes validation and then finds no domain id in the run dir.
  const Result known = run_fault(dir_, run_dir_, {"silence", "--node", "v3"});
  EXPECT_EQ(known.exit_code, 2) << known.output;
  EXPECT_NE(known.output.find("no domain id"), std::string::npos) << known.output;
}

// ---- against a stand-in channel ------------------------------------------------------------

class FaultCommandSwarmTest : public ShoalTest {
 protected:
  void SetUp() override {
    ShoalTest::SetUp();
    shoal::deploy::LauncherState state;
    state.phase = "running";
    state.run_dir = dir_.path();
    state.domain_id = static_cast<int>(domain_.id());
    shoal::deploy::write_launcher_state(shoal::deploy::launcher_state_path(dir_.path()), state);
    dir_.write("scenario.yaml", "name: fault-test\nvehicles: {count: 4}\n");
  }

  // The FaultCommands of the first take that finds any (empty when none came within the bound).
  std::vector<dds::Owned<shoal_msg_FaultCommand>> next_commands(std::chrono::milliseconds timeout = 10s) {
    std::vector<dds::Owned<shoal_msg_FaultCommand>> samples;
    eventually([&] {
      samples = commands_.take();
      return !samples.empty();
    }, timeout);
    return samples;
  }

  // Answers like the channel, again every 50 ms until `shoal fault` exits: the writer may not
  // have matched its reader yet, and the topic is volatile (a duplicate answer is harmless).
  void answer(ShoalFault& fault, std::uint32_t fault_id, shoal_msg_FaultKind kind, bool active,
              const std::string& description) {
    shoal_msg_FaultEvent event{};
    event.fault_id = fault_id;
    event.k = 12;
    event.t = 0.24;
    event.kind = kind;
    event.active = active;
    dds::set_string(event.description, description);
    const bool ended = eventually([&] {
      if (events_.matched() > 0) events_.write(event);
      return !fault.running();
    }, 10s);
    EXPECT_TRUE(ended) << "shoal fault did not exit after the answer";
  }

  TempDir dir_;
  shoal::DomainLease domain_ = shoal::allocate_domain();
  dds::Participant participant_{static_cast<dds_domainid_t>(domain_.id())};
  dds::Topic<shoal_msg_FaultCommand> command_topic_{participant_};
  dds::Topic<shoal_msg_FaultEvent> event_topic_{participant_};
  dds::Qos qos_ = dds::Qos::lockstep();
  dds::Reader<shoal_msg_FaultCommand> commands_{participant_, command_topic_, qos_};
  dds::Writer<shoal_msg_FaultEvent> events_{participant_, event_topic_, qos_};
};

TEST_F(FaultCommandSwarmTest, CutBothWaysForADurationTakesEffect) {
  ShoalFault fault(dir_, dir_.path(), {"cut", "--from", "v0", "--to", "rosv", "--both", "--for", "30"});
  const auto commands = next_commands();
  ASSERT_EQ(commands.size(), 1u) << "one command per `shoal fault`";
  const shoal_msg_FaultCommand& c = *commands.front();
  EXPECT_EQ(c.fault_id, 1001u);  // the first command id: above the scenario's (none) and 1000
  EXPECT_EQ(c.kind, shoal_msg_FAULT_CUT_LINK);
  EXPECT_EQ(c.src, 1);  // v0
  EXPECT_EQ(c.dst, 0);  // rosv
  EXPECT_TRUE(c.both_ways);
  EXPECT_DOUBLE_EQ(c.duration_s, 30.0);
  EXPECT_LT(c.start_t, 0.0);  // at once
  EXPECT_STREQ(c.origin, "shoal fault");
  answer(fault, c.fault_id, c.kind, true, "cut_link v0 <-> rosv (shoal fault)");
  const Result result = fault.finish();
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("fault 1001 at tick 12 (t = 0.24 s): cut_link v0 <-> rosv"), std::string::npos)
      << result.output;
}

TEST_F(FaultCommandSwarmTest, EveryKindIsSentAsTheChannelReadsIt) {
  {  // silence: the node in src, until cleared
    ShoalFault fault(dir_, dir_.path(), {"silence", "--node", "v2"});
    const auto commands = next_commands();
    ASSERT_EQ(commands.size(), 1u);
    const auto& command = commands.front();
    EXPECT_EQ(command->fault_id, 1001u);
    EXPECT_EQ(command->kind, shoal_msg_FAULT_SILENCE_NODE);
    EXPECT_EQ(command->src, 3);
    EXPECT_LT(command->duration_s, 0.0);
    answer(fault, command->fault_id, command->kind, true, "silence_node v2");
    EXPECT_EQ(fault.finish().exit_code, 0);
  }
  {  // loss on every link: src = BROADCAST
    ShoalFault fault(dir_, dir_.path(), {"loss", "--value", "0.25", "--for", "20"});
    const auto commands = next_commands();
    ASSERT_EQ(commands.size(), 1u);
    const auto& command = commands.front();
    EXPECT_EQ(command->fault_id, 1002u);  // ids count up in the run dir
    EXPECT_EQ(command->kind, shoal_msg_FAULT_OVERRIDE_LOSS);
    EXPECT_EQ(command->src, shoal_msg_BROADCAST);
    EXPECT_DOUBLE_EQ(command->value, 0.25);
    EXPECT_DOUBLE_EQ(command->duration_s, 20.0);
    answer(fault, command->fault_id, command->kind, true, "set_loss 0.25 on every link");
    EXPECT_EQ(fault.finish().exit_code, 0);
  }
  {  // latency on one link, one way
    ShoalFault fault(dir_, dir_.path(), {"latency", "--value", "2.0", "--from", "v3", "--to", "v1"});
    const auto commands = next_commands();
    ASSERT_EQ(commands.size(), 1u);
    const auto& command = commands.front();
    EXPECT_EQ(command->kind, shoal_msg_FAULT_OVERRIDE_LATENCY);
    EXPECT_EQ(command->src, 4);
    EXPECT_EQ(command->dst, 2);
    EXPECT_FALSE(command->both_ways);
    EXPECT_DOUBLE_EQ(command->value, 2.0);
    answer(fault, command->fault_id, command->kind, true, "set_latency 2 s v3 -> v1");
    EXPECT_EQ(fault.finish().exit_code, 0);
  }
  {  // partition: groups[i] = group of node i; v3, named nowhere, forms a group of its own
    ShoalFault fault(dir_, dir_.path(), {"partition", "--group", "rosv,v0", "--group", "v1,v2"});
    const auto commands = next_commands();
    ASSERT_EQ(commands.size(), 1u);
    const auto& command = commands.front();
    EXPECT_EQ(command->kind, shoal_msg_FAULT_PARTITION);
    const auto groups = dds::sequence_view(command->groups);
    EXPECT_EQ(std::vector<std::uint16_t>(groups.begin(), groups.end()),
              (std::vector<std::uint16_t>{0, 0, 1, 1, 2}));
    answer(fault, command->fault_id, command->kind, true, "partition");
    EXPECT_EQ(fault.finish().exit_code, 0);
  }
  {  // clear: the cleared id is the command's id; "cleared" answers it
    ShoalFault fault(dir_, dir_.path(), {"clear", "--id", "1001"});
    const auto commands = next_commands();
    ASSERT_EQ(commands.size(), 1u);
    const auto& command = commands.front();
    EXPECT_EQ(command->fault_id, 1001u);
    EXPECT_EQ(command->kind, shoal_msg_FAULT_CLEAR);
    answer(fault, 1001, shoal_msg_FAULT_SILENCE_NODE, false, "cleared (shoal fault): silence_node v2");
    const Result result = fault.finish();
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("cleared"), std::string::npos) << result.output;
  }
}

TEST_F(FaultCommandSwarmTest, ARefusalExitsOne) {
  ShoalFault fault(dir_, dir_.path(), {"clear", "--id", "77"});
  ASSERT_EQ(next_commands().size(), 1u);
  answer(fault, 77, shoal_msg_FAULT_CUT_LINK, false,
         "refused (shoal fault): clear of fault 77 which is not in effect");
  const Result result = fault.finish();
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("refused (shoal fault): clear of fault 77"), std::string::npos) << result.output;
}

TEST_F(FaultCommandSwarmTest, NoAnswerWithinTheTimeoutExitsOne) {
  ShoalFault fault(dir_, dir_.path(), {"silence", "--node", "v0", "--timeout", "1"});
  ASSERT_EQ(next_commands().size(), 1u);
  const Result result = fault.finish();  // nobody answers
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("no FaultEvent answered it within 1 s"), std::string::npos) << result.output;
}

TEST_F(FaultCommandLineTest, NoSwarmOnTheDomainExitsOne) {
  const shoal::DomainLease domain = shoal::allocate_domain();  // nobody is on it
  shoal::deploy::LauncherState state;
  state.domain_id = static_cast<int>(domain.id());
  shoal::deploy::write_launcher_state(shoal::deploy::launcher_state_path(run_dir_), state);
  const auto started = std::chrono::steady_clock::now();
  const Result result = run_fault(dir_, run_dir_, {"silence", "--node", "v0", "--vehicles", "2", "--timeout", "0.5"});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("no running swarm on domain " + std::to_string(domain.id())), std::string::npos)
      << result.output;
  EXPECT_LT(std::chrono::steady_clock::now() - started, 10s);
}

}  // namespace
