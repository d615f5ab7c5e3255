// Expansion of services into instances, and variable substitution.
#include "shoal/deploy/instances.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>

#include "test_support.hpp"

namespace shoal::deploy {
namespace {

using shoal::test::ShoalTest;
using shoal::test::TempDir;

ExpansionContext test_context() {
  ExpansionContext context;
  context.domain_id = 17;
  context.run_dir = "/runs/r1";
  context.seed = 42;
  context.source_dir = "/src/shoal";
  context.bin_dir = "/opt/shoal/bin";
  context.dds_uri = "file:///src/shoal/deploy/cyclonedds-loopback.xml";
  return context;
}

std::string env_value(const Instance& instance, const std::string& name) {
  for (const auto& [key, value] : instance.env) {
    if (key == name) return value;
  }
  return "<unset>";
}

class InstancesTest : public ShoalTest {};

TEST_F(InstancesTest, ReplicasExpandToNumberedInstancesInStartOrder) {
  const auto manifest = parse_manifest(R"(
services:
  - {name: follower, binary: /bin/true, replicas: 3, order: 2}
  - {name: leader, binary: /bin/true, order: 1}
  - {name: tools, binary: /bin/true, replicas: 1, order: 2}
)",
                                       "run.yaml");
  const auto instances = expand_instances(manifest, test_context());
  std::vector<std::string> names;
  for (const auto& instance : instances) names.push_back(instance.name);
  EXPECT_EQ(names, (std::vector<std::string>{"leader", "follower-0", "follower-1", "follower-2",
                                             "tools"}));
  EXPECT_EQ(instances[3].service, "follower");
  EXPECT_EQ(instances[3].replica, 2);
  EXPECT_EQ(instances[0].replica, 0);
}

TEST_F(InstancesTest, SubstitutesEveryBuiltinVariable) {
  const auto manifest = parse_manifest(R"(
services:
  - name: vehicle
    binary: /bin/true
    replicas: 2
    args: ["--id=${REPLICA}", "${INSTANCE}", "${DOMAIN_ID}", "${RUN_DIR}/x", "${SEED}",
           "${SOURCE_DIR}", "${ROLE}", "cost $$5", "$HOME", "a$"]
    env: {WHO: "${INSTANCE}@${DOMAIN_ID}"}
)",
                                       "run.yaml");
  auto context = test_context();
  context.vars["ROLE"] = "follower";
  const auto instances = expand_instances(manifest, context);
  ASSERT_EQ(instances.size(), 2u);
  EXPECT_EQ(instances[1].args,
            (std::vector<std::string>{"--id=1", "vehicle-1", "17", "/runs/r1/x", "42", "/src/shoal",
                                      "follower", "cost $5", "$HOME", "a$"}));
  EXPECT_EQ(env_value(instances[0], "WHO"), "vehicle-0@17");
  EXPECT_EQ(instances[0].command().front(), "/bin/true");
  EXPECT_EQ(instances[0].command().size(), 11u);
}

TEST_F(InstancesTest, EnvironmentCarriesTheRunAndTheLoopbackConfig) {
  const auto manifest = parse_manifest(R"(
services:
  - {name: a, binary: /bin/true, env: {X: "1"}}
  - {name: b, binary: /bin/true, env: {CYCLONEDDS_URI: "file:///mine.xml"}}
)",
                                       "run.yaml");
  const auto instances = expand_instances(manifest, test_context());
  const auto& a = instances[0];
  EXPECT_EQ(a.env.front(), (std::pair<std::string, std::string>{"X", "1"}));
  EXPECT_EQ(env_value(a, "SHOAL_DOMAIN_ID"), "17");
  EXPECT_EQ(env_value(a, "SHOAL_RUN_DIR"), "/runs/r1");
  EXPECT_EQ(env_value(a, "SHOAL_INSTANCE"), "a");
  EXPECT_EQ(env_value(a, "CYCLONEDDS_URI"), "file:///src/shoal/deploy/cyclonedds-loopback.xml");
  // A manifest that sets its own DDS config keeps it, once.
  const auto& b = instances[1];
  EXPECT_EQ(env_value(b, "CYCLONEDDS_URI"), "file:///mine.xml");
  EXPECT_EQ(std::count_if(b.env.begin(), b.env.end(),
                          [](const auto& entry) { return entry.first == "CYCLONEDDS_URI"; }),
            1);
}

TEST_F(InstancesTest, UnknownVariableIsRefusedNamingLineAndKey) {
  const auto manifest = parse_manifest(R"(services:
  - name: a
    binary: /bin/true
    args: [ok, "${DOMIAN_ID}"]
)",
                                       "run.yaml");
  try {
    expand_instances(manifest, test_context());
    FAIL() << "accepted ${DOMIAN_ID}";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "run.yaml");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.key(), "services.0.args.1");
    EXPECT_EQ(e.value(), "${DOMIAN_ID}");
    const std::string message = e.what();
    EXPECT_NE(message.find("DOMIAN_ID"), std::string::npos) << message;
    EXPECT_NE(message.find("DOMAIN_ID"), std::string::npos) << message;  // the allowed list
  }
}

TEST_F(InstancesTest, UnknownVariableInEnvAndUnclosedBraceAreRefused) {
  const auto env_manifest = parse_manifest(
      "services:\n  - name: a\n    binary: /bin/true\n    env: {A: \"${NOPE}\"}\n", "run.yaml");
  try {
    expand_instances(env_manifest, test_context());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "services.0.env.A");
    EXPECT_EQ(e.line(), 4);
  }
  const auto brace_manifest =
      parse_manifest("services:\n  - {name: a, binary: /bin/true, args: [\"${SEED\"]}\n", "run.yaml");
  EXPECT_THROW(expand_instances(brace_manifest, test_context()), ConfigError);
}

TEST_F(InstancesTest, VarsAreOnlyWhatWasGiven) {
  const auto manifest = parse_manifest(
      "services:\n  - {name: a, binary: /bin/true, args: [\"${ROLE}\"]}\n", "run.yaml");
  EXPECT_THROW(expand_instances(manifest, test_context()), ConfigError);
}

TEST_F(InstancesTest, BinariesResolveAgainstTheBinDirThenPath) {
  TempDir dir;
  const auto tool = dir.write("bin/shoal-tool", "#!/bin/sh\n");
  ::chmod(tool.c_str(), 0755);
  EXPECT_EQ(resolve_binary("shoal-tool", dir.path() / "bin"), tool);
  EXPECT_EQ(resolve_binary("/bin/sh", dir.path() / "bin"), "/bin/sh");
  // A bare name that is not in the bin dir comes from PATH.
  const auto sh = resolve_binary("sh", dir.path() / "bin");
  EXPECT_TRUE(sh.is_absolute()) << sh;
  EXPECT_EQ(sh.filename(), "sh");
  // A relative path stays under the bin dir, found or not.
  EXPECT_EQ(resolve_binary("sub/none", dir.path() / "bin"), dir.path() / "bin/sub/none");
}

TEST_F(InstancesTest, ManifestBinDirWinsOverTheContext) {
  TempDir dir;
  const auto file = dir.write("run.yaml", "bin_dir: tools\nservices:\n  - {name: a, binary: x}\n");
  const auto manifest = load_manifest(file);
  const auto instances = expand_instances(manifest, test_context());
  EXPECT_EQ(instances[0].binary, dir.path() / "tools/x");
}

TEST_F(InstancesTest, MissingBinaryIsRefusedOnlyWhenRequired) {
  const auto manifest = parse_manifest(
      "services:\n  - name: a\n    binary: /nonexistent/shoal-x\n", "run.yaml");
  auto context = test_context();
  EXPECT_NO_THROW(expand_instances(manifest, context));  // compose writes it anyway
  context.require_binaries = true;
  try {
    expand_instances(manifest, context);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "services.0.binary");
    EXPECT_EQ(e.value(), "/nonexistent/shoal-x");
  }
}

TEST_F(InstancesTest, TheExampleManifestExpands) {
  const auto manifest = load_manifest(shoal::test::source_dir() / "deploy/manifests/example.yaml");
  auto context = test_context();
  context.vars["MESSAGE"] = "hi";
  const auto instances = expand_instances(manifest, context);
  ASSERT_EQ(instances.size(), 8u);
  EXPECT_EQ(instances.front().name, "leader");
  EXPECT_EQ(instances[6].name, "follower-5");
  EXPECT_EQ(instances.back().name, "heartbeat");
  EXPECT_NE(instances[6].args[1].find("follower-5 (replica 5) says hi"), std::string::npos);
}

TEST_F(InstancesTest, InstanceNames) {
  EXPECT_EQ(instance_name("leader", 1, 0), "leader");
  EXPECT_EQ(instance_name("follower", 6, 3), "follower-3");
}

// A service on a host with an exec prefix starts through it, its environment on the command line
// (ssh does not carry it), and joins DDS with its host's config; one on the launcher's host
// starts as it is, with that host's config.
TEST_F(InstancesTest, HostsGiveTheExecPrefixAndTheirOwnDdsConfig) {
  const auto manifest = parse_manifest(R"(
hosts:
  - {name: base, address: 198.51.100.1}
  - {name: auv0, address: 198.51.100.10, exec: [ip, netns, exec, "ns-${INSTANCE}"]}
services:
  - {name: physics, binary: /bin/true, args: [--x]}
  - {name: v0, binary: /bin/true, args: [--id, "1"], host: auv0, env: {A: "b"}}
)",
                                       "run.yaml");
  const auto instances = expand_instances(manifest, test_context());
  ASSERT_EQ(instances.size(), 2u);
  const Instance& physics = instances[0];
  EXPECT_EQ(physics.host, "base");
  EXPECT_TRUE(physics.exec.empty());
  EXPECT_EQ(physics.launch_command(), physics.command());
  EXPECT_EQ(env_value(physics, "CYCLONEDDS_URI"), "file:///runs/r1/dds/base.xml");
  const Instance& v0 = instances[1];
  EXPECT_EQ(v0.host, "auv0");
  EXPECT_EQ(env_value(v0, "CYCLONEDDS_URI"), "file:///runs/r1/dds/auv0.xml");
  EXPECT_EQ(v0.command(), (std::vector<std::string>{"/bin/true", "--id", "1"}));
  const std::vector<std::string> launched = v0.launch_command();
  ASSERT_GE(launched.size(), 8u);
  EXPECT_EQ((std::vector<std::string>(launched.begin(), launched.begin() + 5)),
            (std::vector<std::string>{"ip", "netns", "exec", "ns-v0", "env"}));
  EXPECT_NE(std::find(launched.begin(), launched.end(), "A=b"), launched.end());
  EXPECT_NE(std::find(launched.begin(), launched.end(), "SHOAL_DOMAIN_ID=17"), launched.end());
  EXPECT_NE(std::find(launched.begin(), launched.end(), "CYCLONEDDS_URI=file:///runs/r1/dds/auv0.xml"), launched.end());
  EXPECT_EQ((std::vector<std::string>(launched.end() - 3, launched.end())),
            (std::vector<std::string>{"/bin/true", "--id", "1"}));
}

// After an ssh prefix the remote shell gets one command line: its words come back as they were,
// quotes, semicolons and dollars included (checked by handing the line to sh, as sshd would).
TEST_F(InstancesTest, AnSshPrefixGetsOneShellQuotedCommandLine) {
  const auto manifest = parse_manifest(R"(
hosts:
  - {name: base, address: 198.51.100.1}
  - {name: auv0, address: 198.51.100.10, exec: [ssh, -tt, auv0]}
services:
  - {name: v0, binary: /bin/echo, args: ["it's; $$HOME `x` \\n"], host: auv0, env: {A: "b c"}}
)",
                                       "run.yaml");
  const auto instances = expand_instances(manifest, test_context());
  const std::vector<std::string> launched = instances[0].launch_command();
  ASSERT_EQ(launched.size(), 4u);
  EXPECT_EQ((std::vector<std::string>(launched.begin(), launched.begin() + 3)),
            (std::vector<std::string>{"ssh", "-tt", "auv0"}));
  FILE* shell = ::popen(("/bin/sh -c " + std::string("'") + [&] {
                          std::string escaped;
                          for (char c : launched[3]) escaped += c == '\'' ? std::string("'\\''") : std::string(1, c);
                          return escaped;
                        }() + "'").c_str(),
                        "r");
  ASSERT_NE(shell, nullptr);
  std::string out;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, shell) != nullptr) out += buffer;
  ASSERT_EQ(::pclose(shell), 0) << launched[3];
  EXPECT_EQ(out, "it's; $HOME `x` \\n\n") << launched[3];
}

}  // namespace
}  // namespace shoal::deploy
