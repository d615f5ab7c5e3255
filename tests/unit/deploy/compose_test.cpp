// docker-compose.yml from the manifest: parses as YAML, host networking, and exactly the
// instances and commands `shoal up` starts (the same expand_instances()).
#include "shoal/deploy/compose.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "test_support.hpp"

namespace shoal::deploy {
namespace {

using shoal::test::ShoalTest;
using shoal::test::TempDir;

constexpr const char* kManifest = R"(
services:
  - name: physics
    binary: /bin/sh
    args: [-c, "echo physics ${DOMAIN_ID}; sleep 1"]
    restart: always
  - name: follower
    binary: /bin/sh
    replicas: 3
    order: 1
    args: [-c, "echo ${INSTANCE} costs $$5", "${REPLICA}"]
    env: {ROLE: follower, LIMIT: "${SEED}"}
    restart: on-failure
    max_restarts: 4
  - name: leader
    binary: /bin/sh
    order: 1
    args: [-c, "true"]
  - name: recorder
    binary: /bin/sh
    order: 5
    args: [-c, "true"]
)";

// compose's literal `$` is `$$`.
std::string unescape(const std::string& text) {
  std::string result;
  for (std::size_t i = 0; i < text.size(); ++i) {
    result += text[i];
    if (text[i] == '$' && i + 1 < text.size() && text[i + 1] == '$') ++i;
  }
  return result;
}

class ComposeTest : public ShoalTest {
 protected:
  void SetUp() override {
    ShoalTest::SetUp();
    ExpansionContext context;
    context.domain_id = 9;
    context.run_dir = "/runs/r9";
    context.seed = 7;
    context.dds_uri = "file:///cfg.xml";
    instances_ = expand_instances(parse_manifest(kManifest, "run.yaml"), context);
    ComposeOptions options;
    options.image = "shoal:test";
    options.run_dir = "/runs/r9";
    text_ = compose_yaml(instances_, options);
    compose_ = YAML::Load(text_);
  }

  std::vector<Instance> instances_;
  std::string text_;
  YAML::Node compose_;
};

TEST_F(ComposeTest, OneServicePerInstanceWithHostNetworking) {
  const YAML::Node services = compose_["services"];
  ASSERT_TRUE(services.IsMap()) << text_;
  ASSERT_EQ(services.size(), instances_.size()) << text_;
  for (const auto& instance : instances_) {
    const YAML::Node service = services[instance.name];
    ASSERT_TRUE(service.IsMap()) << instance.name << "\n" << text_;
    EXPECT_EQ(service["network_mode"].as<std::string>(), "host");
    EXPECT_EQ(service["image"].as<std::string>(), "shoal:test");
    EXPECT_EQ(service["volumes"][0].as<std::string>(), "/runs/r9:/runs/r9");
  }
}

TEST_F(ComposeTest, CommandsAndEnvironmentAreThoseUpStarts) {
  const YAML::Node services = compose_["services"];
  for (const auto& instance : instances_) {
    std::vector<std::string> command;
    for (const auto& word : services[instance.name]["command"]) {
      command.push_back(unescape(word.as<std::string>()));
    }
    EXPECT_EQ(command, instance.command()) << instance.name;
    const YAML::Node environment = services[instance.name]["environment"];
    ASSERT_EQ(environment.size(), instance.env.size());
    for (const auto& [name, value] : instance.env) {
      if (name == "SHOAL_DOMAIN_ID") continue;  // below
      EXPECT_EQ(unescape(environment[name].as<std::string>()), value) << name;
    }
  }
  // `$` is escaped for compose's interpolation.
  EXPECT_EQ(services["follower-1"]["command"][2].as<std::string>(), "echo follower-1 costs $$5");
  EXPECT_EQ(services["follower-1"]["environment"]["LIMIT"].as<std::string>(), "7");
  // The domain is compose's to interpolate: the manifest's, unless SHOAL_DOMAIN_ID is set.
  EXPECT_EQ(services["leader"]["environment"]["SHOAL_DOMAIN_ID"].as<std::string>(), "${SHOAL_DOMAIN_ID:-9}");
  EXPECT_EQ(services["leader"]["environment"]["CYCLONEDDS_URI"].as<std::string>(),
            "file:///cfg.xml");
}

TEST_F(ComposeTest, RestartPoliciesAreMapped) {
  const YAML::Node services = compose_["services"];
  EXPECT_EQ(services["physics"]["restart"].as<std::string>(), "always");
  EXPECT_EQ(services["follower-0"]["restart"].as<std::string>(), "on-failure:4");
  // "no" must stay a string, not YAML's boolean.
  EXPECT_EQ(services["leader"]["restart"].as<std::string>(), "no");
  EXPECT_NE(text_.find("restart: \"no\""), std::string::npos) << text_;
}

TEST_F(ComposeTest, EachInstanceDependsOnThePreviousStartOrder) {
  const YAML::Node services = compose_["services"];
  EXPECT_FALSE(services["physics"]["depends_on"].IsDefined());
  for (const char* name : {"follower-0", "follower-2", "leader"}) {
    ASSERT_EQ(services[name]["depends_on"].size(), 1u) << name;
    EXPECT_EQ(services[name]["depends_on"][0].as<std::string>(), "physics");
  }
  std::vector<std::string> recorder_deps;
  for (const auto& dep : services["recorder"]["depends_on"]) recorder_deps.push_back(dep.as<std::string>());
  EXPECT_EQ(recorder_deps,
            (std::vector<std::string>{"follower-0", "follower-1", "follower-2", "leader"}));
}

// What makes the file run (issue 16): the image's binaries by name (its PATH), the scenario a
// command names mounted read-only at its own path, and the image buildable from deploy/Dockerfile.
TEST_F(ComposeTest, ImageBinariesByNameTheScenarioMountedAndABuild) {
  TempDir dir;
  const auto scenario = dir.write("paper.yaml", "name: paper\n");
  ExpansionContext context;
  context.domain_id = 4;
  context.run_dir = "/runs/r4";
  context.bin_dir = "/opt/shoal/bin";
  const auto instances = expand_instances(
      parse_manifest("services:\n  - {name: v0, binary: shoal-vehicle, args: [--scenario, \"" + scenario.string() +
                         "\", --run-dir, /runs/r4/x.yaml]}\n",
                     "run.yaml"),
      context);
  ComposeOptions options;
  options.run_dir = "/runs/r4";
  options.bin_dir = "/opt/shoal/bin";
  options.build_context = "/src/shoal";
  const YAML::Node v0 = YAML::Load(compose_yaml(instances, options))["services"]["v0"];
  EXPECT_EQ(v0["image"].as<std::string>(), "shoal:bookworm");
  EXPECT_EQ(v0["command"][0].as<std::string>(), "shoal-vehicle");
  EXPECT_EQ(v0["build"]["context"].as<std::string>(), "/src/shoal");
  EXPECT_EQ(v0["build"]["dockerfile"].as<std::string>(), "deploy/Dockerfile");
  ASSERT_EQ(v0["volumes"].size(), 2u);
  EXPECT_EQ(v0["volumes"][0].as<std::string>(), "/runs/r4:/runs/r4");
  EXPECT_EQ(v0["volumes"][1].as<std::string>(), scenario.string() + ":" + scenario.string() + ":ro");
  EXPECT_EQ(v0["environment"]["SHOAL_DOMAIN_ID"].as<std::string>(), "${SHOAL_DOMAIN_ID:-4}");
}

}  // namespace
}  // namespace shoal::deploy
