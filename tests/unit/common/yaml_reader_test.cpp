// The generic YAML reader: typed values with defaults, ranges, choices, unknown keys and
// overrides, each refusal naming the file, the 1-based line, the dotted key, the value and
// what is allowed. Documents are written inline; line numbers are counted from them.
#include "shoal/common/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace shoal {
namespace {

enum class Colour { kRed, kGreen };
constexpr std::array<std::pair<std::string_view, Colour>, 2> kColours{
    {{"red", Colour::kRed}, {"green", Colour::kGreen}}};

class YamlReaderTest : public test::ShoalTest {
 protected:
  static YamlReader reader(const std::string& text, const std::string& file = "test.yaml") {
    return YamlReader(parse_yaml(text, file), file);
  }
  // The ConfigError `action` throws; fails the test when it throws none.
  static ConfigError error_of(const std::function<void()>& action) {
    try {
      action();
    } catch (const ConfigError& error) {
      return error;
    }
    ADD_FAILURE() << "no ConfigError was thrown";
    return ConfigError({.file = "none"});
  }
};

TEST_F(YamlReaderTest, ReadsTypedValuesAndFallsBackToDefaults) {
  const YamlReader root = reader(
      "count: 3\n"
      "gain: 2.5e-1\n"
      "seed: 0x10\n"
      "offset: -7\n"
      "enabled: yes\n"
      "name: swarm\n"
      "position: [1, 2.5, -3]\n"
      "list: [0.5, 1]\n"
      "colour: green\n");
  EXPECT_EQ(root.read("count", 0), 3);
  EXPECT_DOUBLE_EQ(root.read("gain", 0.0), 0.25);
  EXPECT_EQ(root.read<unsigned long>("seed", 0), 16u);
  EXPECT_EQ(root.read<long>("offset", 0), -7);
  EXPECT_TRUE(root.read("enabled", false));
  EXPECT_EQ(root.read<std::string>("name", ""), "swarm");
  EXPECT_EQ(root.read("position", Eigen::Vector3d::Zero().eval()), Eigen::Vector3d(1, 2.5, -3));
  EXPECT_EQ(root.read("list", std::vector<double>{}), (std::vector<double>{0.5, 1.0}));
  EXPECT_EQ(root.choice("colour", Colour::kRed, Choices<Colour>(kColours)), Colour::kGreen);
  EXPECT_DOUBLE_EQ(root.read("absent", 4.5), 4.5);
  EXPECT_FALSE(root.read_optional<double>("absent").has_value());
  EXPECT_NO_THROW(root.finish());
}

TEST_F(YamlReaderTest, OutOfRangeNamesFileLineKeyValueAndRange) {
  const YamlReader root = reader(
      "# a scenario\n"
      "name: x\n"
      "run:\n"
      "  tick_s: 0.02\n"
      "\n"
      "vehicles:\n"
      "  count: 4\n"
      "\n"
      "# eq. 24\n"
      "potentials:\n"
      "  R: 5\n"
      "  k_s: -3\n",
      "scenario.yaml");
  const ConfigError error =
      error_of([&] { root.section("potentials").read("k_s", 10.0, Range::positive()); });
  EXPECT_STREQ(error.what(),
               "scenario.yaml:12: key 'potentials.k_s': value '-3' is out of range; allowed: > 0");
  EXPECT_EQ(error.file(), "scenario.yaml");
  EXPECT_EQ(error.line(), 12);
  EXPECT_EQ(error.key(), "potentials.k_s");
  EXPECT_EQ(error.value(), "-3");
  EXPECT_EQ(error.allowed(), "> 0");
}

TEST_F(YamlReaderTest, WrongTypesAreRefused) {
  const YamlReader root = reader(
      "a:\n"
      "  count: four\n"
      "  gain: \"2\"\n"
      "  flag: maybe\n"
      "  ratio: 1.5\n"
      "  seed: -1\n"
      "  position: [1, 2]\n"
      "  vector: 3\n"
      "  nested: {x: 1}\n"
      "  infinite: .inf\n"
      "  empty:\n"
      "  big: 99999999999\n");
  const YamlReader a = root.section("a");
  EXPECT_STREQ(
      error_of([&] { a.read("count", 0, Range::closed(1, 16)); }).what(),
      "test.yaml:2: key 'a.count': value 'four' is not an integer; allowed: an integer in [1, 16]");
  EXPECT_STREQ(
      error_of([&] { a.read("gain", 0.0); }).what(),
      "test.yaml:3: key 'a.gain': value '2' is a quoted string, not a number; allowed: a number");
  EXPECT_STREQ(error_of([&] { a.read("flag", false); }).what(),
               "test.yaml:4: key 'a.flag': value 'maybe' is not a boolean; allowed: true or false");
  EXPECT_EQ(error_of([&] { a.read("ratio", 0); }).line(), 5);
  EXPECT_EQ(error_of([&] { a.read<unsigned long>("seed", 0); }).problem(),
            "is not a non-negative integer");
  EXPECT_STREQ(
      error_of([&] { a.read("position", Eigen::Vector3d::Zero().eval()); }).what(),
      "test.yaml:7: key 'a.position': value '[1, 2]' has 2 elements; allowed: a list of 3 numbers");
  EXPECT_EQ(error_of([&] { a.read("vector", std::vector<double>{}); }).problem(), "is not a list");
  EXPECT_STREQ(error_of([&] { a.read("nested", 0.0); }).what(),
               "test.yaml:9: key 'a.nested': value '{x: 1}' is not a number; allowed: a number");
  EXPECT_EQ(error_of([&] { a.read("infinite", 0.0); }).problem(), "is not a number");
  const ConfigError empty = error_of([&] { a.read("empty", 0.0, Range::non_negative()); });
  EXPECT_EQ(empty.line(), 11);
  EXPECT_EQ(empty.problem(), "has no value");
  EXPECT_EQ(empty.allowed(), "a number >= 0");
  EXPECT_STREQ(error_of([&] { a.read("big", 0); }).what(),
               "test.yaml:12: key 'a.big': value '99999999999' is too large; allowed: an integer "
               "(from -2147483648 to 2147483647)");
  EXPECT_EQ(a.read<long>("big", 0), 99999999999L);
}

TEST_F(YamlReaderTest, ElementErrorsNameTheirIndexAndLine) {
  const YamlReader root = reader(
      "obstacles:\n"
      "  - center_m: [1, 2, 3]\n"
      "  - center_m: [4, 5,\n"
      "      x]\n");
  const std::vector<YamlReader> items = root.child("obstacles").elements();
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].read("center_m", Eigen::Vector3d::Zero().eval()), Eigen::Vector3d(1, 2, 3));
  const ConfigError error =
      error_of([&] { items[1].read("center_m", Eigen::Vector3d::Zero().eval()); });
  EXPECT_EQ(error.key(), "obstacles.1.center_m.2");
  EXPECT_EQ(error.line(), 4);
  EXPECT_EQ(error.value(), "x");
}

TEST_F(YamlReaderTest, BadChoiceSuggestsTheClosestName) {
  const YamlReader root = reader("colour: gren\n");
  EXPECT_STREQ(
      error_of([&] { root.choice("colour", Colour::kRed, Choices<Colour>(kColours)); }).what(),
      "test.yaml:1: key 'colour': value 'gren' is not one of the choices (did you mean "
      "'green'?); allowed: red, green");
}

TEST_F(YamlReaderTest, UnknownKeysAreRefusedWithASuggestion) {
  const YamlReader root = reader(
      "potentials:\n"
      "  R: 5\n"
      "  k_ss: 9\n");
  const YamlReader potentials = root.section("potentials");
  potentials.read("R", 5.0);
  potentials.read("k_s", 10.0);
  potentials.read("k_p", 0.1);
  root.finish();  // the root's only key was read
  EXPECT_STREQ(error_of([&] { potentials.finish(); }).what(),
               "test.yaml:3: key 'potentials.k_ss' is not known (did you mean 'k_s'?); allowed: R, "
               "k_s, k_p");
}

TEST_F(YamlReaderTest, ReadsThroughAnyReaderAtTheSameKeyCount) {
  const YamlReader root = reader("a:\n  b: 1\n  c: 2\n");
  root.section("a").read("b", 0);
  root.section("a").read("c", 0);
  EXPECT_NO_THROW(root.section("a").finish());
  const YamlReader other = reader("a:\n  b: 1\n  zz: 2\n");
  other.section("a").read("b", 0);
  EXPECT_EQ(error_of([&] { other.section("a").finish(); }).key(), "a.zz");
}

TEST_F(YamlReaderTest, DuplicateKeysAreRefused) {
  const YamlReader root = reader("a: 1\nb: 2\na: 3\n");
  root.read("a", 0);
  root.read("b", 0);
  const ConfigError error = error_of([&] { root.finish(); });
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.problem(), "is written twice");
}

TEST_F(YamlReaderTest, MissingRequiredKeyPointsAtItsSection) {
  const YamlReader root = reader(
      "name: x\n"
      "slot:\n"
      "  start_s: 0\n");
  const ConfigError error = error_of([&] { root.section("slot").require<std::string>("node"); });
  EXPECT_STREQ(error.what(), "test.yaml:2: key 'slot.node' is missing; allowed: a string");
}

TEST_F(YamlReaderTest, NullSectionsAreEmptyAndAbsentOnesReadAsDefaults) {
  const YamlReader root = reader("run:\nother: 1\n");
  EXPECT_DOUBLE_EQ(root.section("run").read("tick_s", 0.02), 0.02);
  EXPECT_DOUBLE_EQ(root.section("absent").read("tick_s", 0.5), 0.5);
  EXPECT_EQ(error_of([&] { root.section("other"); }).problem(), "is not a section");
  const YamlReader empty = reader("");
  EXPECT_EQ(empty.read("x", 3), 3);
  EXPECT_NO_THROW(empty.finish());
  EXPECT_EQ(error_of([] { reader("- a\n- b\n"); }).problem(), "is not a map of sections");
}

TEST_F(YamlReaderTest, OptionalValuesAcceptTheNoneWord) {
  const YamlReader root = reader("a: auto\nb: ~\nc: 2\nd: \"auto\"\n");
  EXPECT_FALSE(root.read_optional<double>("a", Range::positive(), "auto").has_value());
  EXPECT_FALSE(root.read_optional<double>("b").has_value());
  EXPECT_EQ(root.read_optional<double>("c"), 2.0);
  EXPECT_EQ(root.read_optional<std::string>("d", {}, "auto"), "auto");  // quoted: the string
}

TEST_F(YamlReaderTest, AtPathFindsNestedKeysAndTheNearestLineOfMissingOnes) {
  const YamlReader root = reader(
      "sensors:\n"
      "  obstacle:\n"
      "    range_m: 10\n"
      "list:\n"
      "  - {a: 1}\n"
      "  - {a: 2}\n");
  EXPECT_EQ(root.at_path("sensors.obstacle.range_m").line(), 3);
  EXPECT_EQ(root.at_path("sensors.obstacle.fov_deg").line(), 2);
  EXPECT_EQ(root.at_path("list.1.a").line(), 6);
  EXPECT_EQ(root.at_path("list.1.a").text(), "2");
  EXPECT_FALSE(root.at_path("list.7.a").present());
  EXPECT_EQ(root.at_path("nothing.here").line(), 0);  // no enclosing key exists
}

TEST_F(YamlReaderTest, SyntaxErrorsAndMissingFilesNameTheFile) {
  const ConfigError syntax = error_of([] { parse_yaml("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml"); });
  EXPECT_EQ(syntax.file(), "bad.yaml");
  EXPECT_GT(syntax.line(), 0);
  EXPECT_NE(std::string(syntax.what()).find("is not valid YAML"), std::string::npos)
      << syntax.what();
  const ConfigError missing = error_of([] { parse_yaml_file("/nonexistent/scenario.yaml"); });
  EXPECT_EQ(missing.file(), "/nonexistent/scenario.yaml");
  EXPECT_NE(std::string(missing.what()).find("cannot be read"), std::string::npos);
}

TEST_F(YamlReaderTest, DirectoriesAndHugeFilesAreRefusedByName) {
  const test::TempDir dir;
  const std::string folder = dir.path().string();
  const ConfigError directory = error_of([&] { parse_yaml_file(folder); });
  EXPECT_EQ(directory.file(), folder);
  EXPECT_EQ(directory.problem(), "is a directory, not a YAML file");
  const auto huge = dir.write("huge.yaml", "name: " + std::string(kMaxYamlFileBytes, 'a') + "\n");
  const ConfigError too_large = error_of([&] { parse_yaml_file(huge.string()); });
  EXPECT_EQ(too_large.file(), huge.string());
  EXPECT_NE(too_large.problem().find("larger than 8 MiB"), std::string::npos) << too_large.problem();
  EXPECT_LT(std::string(too_large.what()).size(), 200u);
  // Just below the bound it is read as any other file.
  const auto big = dir.write("big.yaml", "name: " + std::string(kMaxYamlFileBytes - 100, 'a') + "\n");
  EXPECT_EQ(parse_yaml_file(big.string())["name"].Scalar().size(), kMaxYamlFileBytes - 100);
}

TEST_F(YamlReaderTest, EchoedValuesAreBounded) {
  EXPECT_EQ(bounded_text("short"), "short");
  EXPECT_EQ(bounded_text("two\nlines"), "two lines");
  const std::string long_text(1000000, 'x');
  EXPECT_EQ(bounded_text(long_text), std::string(80, 'x') + "…(1000000 bytes)");
  // Never cut inside a UTF-8 character: "é" is two bytes, the 80th and 81st.
  const std::string accents = std::string(79, 'x') + "é" + std::string(100, 'y');
  EXPECT_EQ(bounded_text(accents), std::string(79, 'x') + "…(181 bytes)");

  // Every part a ConfigError echoes: the value, the key, the file and the override.
  const ConfigError value = error_of([&] { reader("n: " + long_text + "\n").read<double>("n", 0.0); });
  const std::string message = value.what();
  EXPECT_LT(message.size(), 300u) << message.substr(0, 300);
  EXPECT_NE(message.find("…(1000000 bytes)"), std::string::npos);
  const ConfigError key = error_of([&] { reader(long_text + ": 1\n").finish(); });
  EXPECT_LT(std::string(key.what()).size(), 300u);
  YAML::Node root;
  YamlSource source{"s.yaml", {}};
  const ConfigError set = error_of([&] { apply_overrides(root, {"a.b=" + std::string(100000, '[')}, source); });
  EXPECT_LT(std::string(set.what()).size(), 1000u);
}

TEST_F(YamlReaderTest, RangesDescribeThemselves) {
  EXPECT_EQ(Range().describe(), "");
  EXPECT_EQ(Range::positive().describe(), "> 0");
  EXPECT_EQ(Range::at_least(20).describe(), ">= 20");
  EXPECT_EQ(Range::less_than(1.5).describe(), "< 1.5");
  EXPECT_EQ(Range::closed(0, 1).describe(), "in [0, 1]");
  EXPECT_EQ(Range::left_open(0, 360).describe(), "in (0, 360]");
  EXPECT_TRUE(Range::closed(0, 1).contains(1.0));
  EXPECT_FALSE(Range::left_open(0, 360).contains(0.0));
  EXPECT_FALSE(Range().contains(std::nan("")));
}

TEST_F(YamlReaderTest, NumbersFormatShortAndExact) {
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(150.0), "150");
  EXPECT_EQ(format_number(-2.5e-7), "-2.5e-07");
  for (const double x : {0.1, 1.0 / 3.0, 99.5, 1e-300, 6.02214076e23, -0.02}) {
    const YamlReader root = reader("x: " + format_number(x) + "\n");
    EXPECT_EQ(root.read("x", 0.0), x) << format_number(x);
  }
}

// ---- overrides ----------------------------------------------------------------------------

class YamlOverrideTest : public YamlReaderTest {
 protected:
  // Applies the overrides to `text` and returns a reader over the result.
  YamlReader with(const std::string& text, const std::vector<std::string>& overrides,
                  const FillMissing& fill = {}) {
    YAML::Node root = parse_yaml(text, "s.yaml");
    auto source = std::make_shared<YamlSource>();
    source->file = "s.yaml";
    apply_overrides(root, overrides, *source, fill);
    return YamlReader(root, source);
  }
};

TEST_F(YamlOverrideTest, SetsCreatesAndAppends) {
  const YamlReader root = with(
      "potentials:\n"
      "  k_s: 10\n"
      "obstacles:\n"
      "  - {center_m: [1, 2, 3], diameter_m: 2}\n",
      {"potentials.k_s=9", "run.mode=realtime", "obstacles.0.diameter_m=1.5",
       "obstacles.1={center_m: [4, 5, 6]}", "obstacles.1.diameter_m=3", "vector=[1, 2, 3]",
       "potentials.k_s=8.5"});
  EXPECT_DOUBLE_EQ(root.section("potentials").read("k_s", 0.0), 8.5);  // the last one wins
  EXPECT_EQ(root.section("run").read<std::string>("mode", ""), "realtime");
  const std::vector<YamlReader> obstacles = root.child("obstacles").elements();
  ASSERT_EQ(obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(obstacles[0].read("diameter_m", 0.0), 1.5);
  EXPECT_EQ(obstacles[0].read("center_m", Eigen::Vector3d::Zero().eval()),
            Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(obstacles[1].read("center_m", Eigen::Vector3d::Zero().eval()),
            Eigen::Vector3d(4, 5, 6));
  EXPECT_DOUBLE_EQ(obstacles[1].read("diameter_m", 0.0), 3.0);
  EXPECT_EQ(root.read("vector", Eigen::Vector3d::Zero().eval()), Eigen::Vector3d(1, 2, 3));
}

TEST_F(YamlOverrideTest, ErrorsInOverriddenValuesNameTheOverride) {
  const YamlReader root =
      with("potentials:\n  k_s: 10\n", {"potentials.k_s=-1", "potentials.kx=3"});
  const YamlReader potentials = root.section("potentials");
  EXPECT_STREQ(error_of([&] { potentials.read("k_s", 0.0, Range::positive()); }).what(),
               "s.yaml: --set potentials.k_s=-1: key 'potentials.k_s': value '-1' is out of range; "
               "allowed: > 0");
  const ConfigError unknown = error_of([&] { potentials.finish(); });
  EXPECT_STREQ(
      unknown.what(),
      "s.yaml: --set potentials.kx=3: key 'potentials.kx' is not known (did you mean 'k_s'?); "
      "allowed: k_s");
  EXPECT_EQ(unknown.set_origin(), "potentials.kx=3");
  EXPECT_EQ(unknown.line(), 0);
  // A whole new section is reported at its top key, still naming the override.
  const YamlReader typo = with("a: 1\n", {"potentialz.k_s=1"});
  typo.read("a", 0);
  EXPECT_EQ(error_of([&] { typo.finish(); }).set_origin(), "potentialz.k_s=1");
}

TEST_F(YamlOverrideTest, MalformedOverridesAreRefused) {
  const std::string text = "a: 1\nlist: [1, 2]\n";
  EXPECT_EQ(error_of([&] { with(text, {"no_equals_sign"}); }).problem(), "is not an override");
  EXPECT_EQ(error_of([&] { with(text, {"=3"}); }).problem(), "is not an override");
  EXPECT_EQ(error_of([&] { with(text, {"a..b=3"}); }).problem(), "has an empty part");
  EXPECT_EQ(error_of([&] { with(text, {"a.b=3"}); }).key(), "a.b");
  EXPECT_EQ(error_of([&] { with(text, {"list.x=3"}); }).key(), "list.x");
  const ConfigError past = error_of([&] { with(text, {"list.3=0"}); });
  EXPECT_STREQ(
      past.what(),
      "s.yaml: --set list.3=0: key 'list.3' is past the end of the list 'list' (2 elements); "
      "allowed: an element index from 0 to 2 (2 appends)");
  EXPECT_EQ(error_of([&] { with(text, {"a=[1, 2"}); }).set_origin(), "a=[1, 2");
}

TEST_F(YamlOverrideTest, MissingListsComeFromFillMissing) {
  const auto fill = [](const std::string& key) {
    EXPECT_EQ(key, "comms.slots");
    return YAML::Load("[{node: rosv, length_s: 1}, {node: v0, length_s: 1}]");
  };
  const YamlReader root = with("comms: {}\n", {"comms.slots.1.length_s=2"}, fill);
  const std::vector<YamlReader> slots = root.section("comms").child("slots").elements();
  ASSERT_EQ(slots.size(), 2u);
  EXPECT_EQ(slots[0].read<std::string>("node", ""), "rosv");
  EXPECT_DOUBLE_EQ(slots[1].read("length_s", 0.0), 2.0);
  // Without a filler the list starts empty, so only index 0 (an append) is accepted.
  EXPECT_NO_THROW(with("{}", {"comms.slots.0.node=rosv"}));
  EXPECT_EQ(error_of([&] { with("{}", {"comms.slots.1.node=rosv"}); }).key(), "comms.slots.1");
}

}  // namespace
}  // namespace shoal
