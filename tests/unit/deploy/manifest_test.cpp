// Deployment manifests: what loads, and every refusal naming file, line and key.
#include "shoal/deploy/manifest.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "shoal/common/scenario.hpp"
#include "test_support.hpp"

namespace shoal::deploy {
namespace {

using shoal::test::ShoalTest;
using shoal::test::TempDir;

class ManifestTest : public ShoalTest {
 protected:
  // Expects `text` to be refused at `line` and `key`, with `words` in the message.
  void expect_refused(const std::string& text, int line, const std::string& key,
                      const std::vector<std::string>& words) {
    try {
      parse_manifest(text, "run.yaml");
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), "run.yaml") << e.what();
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.key(), key) << e.what();
      const std::string message = e.what();
      EXPECT_NE(message.find("run.yaml:" + std::to_string(line)), std::string::npos) << message;
      EXPECT_NE(message.find(key), std::string::npos) << message;
      for (const auto& word : words) EXPECT_NE(message.find(word), std::string::npos) << message;
    }
  }
};

TEST_F(ManifestTest, ReadsEveryField) {
  const auto manifest = parse_manifest(R"(
bin_dir: bin
services:
  - name: leader
    binary: /bin/sleep
    args: ["1"]
  - name: follower
    binary: shoal-vehicle
    args: [--id, "${REPLICA}"]
    env: {SHOAL_LOG: debug, COUNT: 3}
    replicas: 6
    restart: on-failure
    max_restarts: 2
    order: 1
    start_delay_s: 0.5
)",
                                       "/srv/deploy/run.yaml");
  ASSERT_EQ(manifest.services.size(), 2u);
  ASSERT_TRUE(manifest.bin_dir);
  EXPECT_EQ(*manifest.bin_dir, "/srv/deploy/bin");

  const auto& leader = manifest.services[0];
  EXPECT_EQ(leader.name, "leader");
  EXPECT_EQ(leader.binary.text, "/bin/sleep");
  EXPECT_EQ(leader.replicas, 1);
  EXPECT_EQ(leader.restart.mode, RestartMode::no);
  EXPECT_EQ(leader.order, 0);
  EXPECT_EQ(leader.start_delay_s, 0);

  const auto& follower = manifest.services[1];
  EXPECT_EQ(follower.replicas, 6);
  EXPECT_EQ(follower.restart.mode, RestartMode::on_failure);
  EXPECT_EQ(follower.restart.max_restarts, 2);
  EXPECT_EQ(follower.order, 1);
  EXPECT_DOUBLE_EQ(follower.start_delay_s, 0.5);
  ASSERT_EQ(follower.args.size(), 2u);
  EXPECT_EQ(follower.args[1].text, "${REPLICA}");
  EXPECT_EQ(follower.args[1].line, 9);
  EXPECT_EQ(follower.args[1].key, "services.1.args.1");
  ASSERT_EQ(follower.env.size(), 2u);
  EXPECT_EQ(follower.env[0].first, "SHOAL_LOG");
  EXPECT_EQ(follower.env[1].second.text, "3");
}

TEST_F(ManifestTest, RestartNoIsTheWordNotABoolean) {
  const auto manifest = parse_manifest("services:\n  - {name: a, binary: /bin/true, restart: no}\n",
                                       "run.yaml");
  EXPECT_EQ(manifest.services[0].restart.mode, RestartMode::no);
  EXPECT_STREQ(restart_mode_name(RestartMode::on_failure), "on-failure");
}

TEST_F(ManifestTest, UnknownKeyIsRefusedWithTheClosestName) {
  expect_refused(R"(services:
  - name: a
    binary: /bin/true
    replica: 3
)",
                 4, "services.0.replica", {"is not known", "replicas"});
}

TEST_F(ManifestTest, UnknownTopLevelKeyIsRefused) {
  expect_refused("services:\n  - {name: a, binary: /bin/true}\nservice: {}\n", 3, "service",
                 {"is not known"});
}

TEST_F(ManifestTest, WrongTypeIsRefused) {
  expect_refused(R"(services:
  - name: a
    binary: /bin/true
    replicas: two
)",
                 4, "services.0.replicas", {"'two'", "an integer"});
}

TEST_F(ManifestTest, OutOfRangeIsRefusedWithTheRange) {
  expect_refused(R"(services:
  - name: a
    binary: /bin/true
    replicas: 0
)",
                 4, "services.0.replicas", {"'0'", "out of range", "[1, 1000]"});
  expect_refused(R"(services:
  - name: a
    binary: /bin/true
    start_delay_s: -1
)",
                 4, "services.0.start_delay_s", {"'-1'", "out of range"});
}

TEST_F(ManifestTest, BadRestartModeIsRefusedWithTheChoices) {
  expect_refused(R"(services:
  - name: a
    binary: /bin/true
    restart: sometimes
)",
                 4, "services.0.restart", {"'sometimes'", "no, on-failure, always"});
}

TEST_F(ManifestTest, MaxRestartsNeedsARestartPolicy) {
  expect_refused(R"(services:
  - name: a
    binary: /bin/true
    max_restarts: 2
)",
                 4, "services.0.max_restarts", {"only allowed with restart"});
}

TEST_F(ManifestTest, ArgsMustBeAList) {
  expect_refused(R"(services:
  - name: a
    binary: /bin/true
    args: --fast
)",
                 4, "services.0.args", {"is not a list"});
}

TEST_F(ManifestTest, MissingBinaryIsRefused) {
  expect_refused("services:\n  - name: a\n    args: []\n", 2, "services.0.binary", {"is missing"});
}

TEST_F(ManifestTest, BadServiceNameIsRefused) {
  expect_refused("services:\n  - name: my service\n    binary: /bin/true\n", 2, "services.0.name",
                 {"'my service'", "letters, digits"});
}

TEST_F(ManifestTest, BadEnvironmentNameIsRefused) {
  expect_refused("services:\n  - name: a\n    binary: /bin/true\n    env: {1X: y}\n", 4,
                 "services.0.env.1X", {"environment variable name"});
}

TEST_F(ManifestTest, InstanceNamesMustStayUniqueAfterExpansion) {
  expect_refused(R"(services:
  - name: follower
    binary: /bin/true
    replicas: 2
  - name: follower-1
    binary: /bin/true
)",
                 5, "services.1.name", {"follower-1", "services.0"});
}

TEST_F(ManifestTest, EmptyOrMissingServicesAreRefused) {
  expect_refused("services: []\n", 1, "services", {"is empty"});
  // A missing top-level key has no line of its own: the message names file and key.
  try {
    parse_manifest("bin_dir: /opt\n", "run.yaml");
    FAIL() << "accepted a manifest without services";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "run.yaml");
    EXPECT_EQ(e.key(), "services");
    EXPECT_NE(std::string(e.what()).find("is missing"), std::string::npos) << e.what();
  }
}

TEST_F(ManifestTest, SyntaxErrorNamesTheLine) {
  try {
    parse_manifest("services:\n  - name: a\n    binary: [unclosed\n", "run.yaml");
    FAIL() << "accepted bad YAML";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "run.yaml");
    EXPECT_GT(e.line(), 0) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid YAML"), std::string::npos) << e.what();
  }
}

TEST_F(ManifestTest, LoadsFromAFileAndNamesIt) {
  TempDir dir;
  const auto file = dir.write("bad.yaml", "services:\n  - name: a\n    binary: /bin/true\n    order: x\n");
  try {
    load_manifest(file);
    FAIL() << "accepted a bad order";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.key(), "services.0.order");
  }
  EXPECT_THROW(load_manifest(dir.path() / "missing.yaml"), ConfigError);
}

// ---- hosts (issue 16) ----------------------------------------------------------------------

TEST_F(ManifestTest, ReadsHostsAndPlacesServices) {
  const auto manifest = parse_manifest(R"(
hosts:
  - {name: base, address: 198.51.100.1}
  - {name: auv0, address: 198.51.100.10, exec: [ssh, -o, BatchMode=yes, auv0]}
services:
  - {name: physics, binary: /bin/true}
  - {name: v0, binary: /bin/true, host: auv0}
)",
                                       "run.yaml");
  ASSERT_EQ(manifest.hosts.size(), 2u);
  EXPECT_EQ(manifest.launcher_host, "base");  // the first host
  EXPECT_TRUE(manifest.hosts[0].exec.empty());
  ASSERT_EQ(manifest.hosts[1].exec.size(), 4u);
  EXPECT_EQ(manifest.hosts[1].exec[3].text, "auv0");
  EXPECT_EQ(manifest.services[0].host, "");
  EXPECT_EQ(manifest.services[1].host, "auv0");
}

TEST_F(ManifestTest, BadHostsAreRefusedNamingLineAndKey) {
  expect_refused("hosts:\n  - {name: a, address: 10.0.0.300}\nservices:\n  - {name: x, binary: /bin/true}\n", 2,
                 "hosts.0.address", {"IPv4"});
  expect_refused("hosts:\n  - {name: a, address: 10.0.0.1}\n  - {name: b, address: 10.0.0.1}\n"
                 "services:\n  - {name: x, binary: /bin/true}\n",
                 3, "hosts.1.address", {"another host"});
  expect_refused("hosts:\n  - {name: a, address: 10.0.0.1}\n  - {name: a, address: 10.0.0.2}\n"
                 "services:\n  - {name: x, binary: /bin/true}\n",
                 3, "hosts.1.name", {"twice"});
  expect_refused("hosts:\n  - {name: launcher, address: 10.0.0.1}\nservices:\n  - {name: x, binary: /bin/true}\n", 2,
                 "hosts.0.name", {"reserved"});
  expect_refused("hosts:\n  - {name: a, address: 10.0.0.1}\nservices:\n  - {name: x, binary: /bin/true, host: b}\n", 4,
                 "services.0.host", {"not one of hosts"});
  expect_refused("services:\n  - {name: x, binary: /bin/true, host: b}\n", 2, "services.0.host",
                 {"the manifest has no hosts"});
  expect_refused("hosts:\n  - {name: a, address: 10.0.0.1}\nlauncher_host: z\nservices:\n  - {name: x, binary: /bin/true}\n",
                 3, "launcher_host", {"not one of hosts"});
  expect_refused("hosts:\n  - {name: a, address: 10.0.0.1, exec: ssh a}\nservices:\n  - {name: x, binary: /bin/true}\n", 2,
                 "hosts.0.exec", {"not a list"});
}

TEST_F(ManifestTest, EachHostsDdsConfigIsItsInterfaceWithEveryHostAPeer) {
  const auto manifest = parse_manifest(R"(
hosts:
  - {name: base, address: 198.51.100.1}
  - {name: auv0, address: 198.51.100.10}
services:
  - {name: x, binary: /bin/true}
)",
                                       "run.yaml");
  const std::string xml = host_dds_config(manifest.hosts, manifest.hosts[1]);
  EXPECT_NE(xml.find("<NetworkInterface address=\"198.51.100.10\" multicast=\"false\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<Peer address=\"198.51.100.1\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<Peer address=\"198.51.100.10\"/>"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("127.0.0.1"), std::string::npos) << xml;
  EXPECT_EQ(host_dds_config_path("/runs/r1", "auv0"), std::filesystem::path("/runs/r1/dds/auv0.xml"));
}

// Issue 33: a run of the largest swarm is kMaxVehicles + 4 participants in one domain (physics,
// channel, ROSV, launcher); Cyclone refuses a participant once indices 0..Max are taken.
TEST_F(ManifestTest, EveryDdsConfigHoldsTheLargestSwarmAndItsObservers) {
  const std::string element = "<MaxAutoParticipantIndex>" + std::to_string(kMaxAutoParticipantIndex) + "<";
  std::ifstream loopback(SHOAL_DDS_CONFIG);
  ASSERT_TRUE(loopback) << SHOAL_DDS_CONFIG;
  std::ostringstream text;
  text << loopback.rdbuf();
  EXPECT_NE(text.str().find(element), std::string::npos) << SHOAL_DDS_CONFIG;
  HostSpec host;
  host.name = "base";
  host.address = "198.51.100.1";
  EXPECT_NE(host_dds_config({host}, host).find(element), std::string::npos);
  const int participants = kMaxVehicles + 4;
  const int observers = 2;  // `shoal fault` and a monitor at once
  EXPECT_LE(participants + observers, kMaxAutoParticipantIndex + 1);
  // Cyclone's default port mapping: a domain's unicast ports stay below the next domain's.
  EXPECT_LT(10 + 2 * kMaxAutoParticipantIndex + 1, 250);
}

TEST_F(ManifestTest, PlacementFileReadsHostsAndPlaces) {
  TempDir dir;
  const auto file = dir.write("hosts.yaml", "hosts:\n  - {name: base, address: 198.51.100.1}\n"
                                            "  - {name: auv0, address: 198.51.100.10, exec: [ip, netns, exec, ns0]}\n"
                                            "place: {v0: auv0}\n");
  const HostPlacement placement = load_host_placement(file);
  EXPECT_EQ(placement.launcher_host, "base");
  ASSERT_EQ(placement.place.size(), 1u);
  EXPECT_EQ(placement.place[0], (std::pair<std::string, std::string>{"v0", "auv0"}));
  const auto bad = dir.write("bad.yaml", "hosts:\n  - {name: base, address: 198.51.100.1}\nplace: {v0: auv9}\n");
  EXPECT_THROW(load_host_placement(bad), ConfigError);
  const auto none = dir.write("none.yaml", "place: {v0: auv0}\n");
  EXPECT_THROW(load_host_placement(none), ConfigError);
}

}  // namespace
}  // namespace shoal::deploy
