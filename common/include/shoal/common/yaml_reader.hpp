#pragma once
// Reading configuration YAML into plain structs, with every error pointing at the input.
//
// A YamlReader walks a YAML::Node and knows where it is: the file it came from, the dotted
// key of the node ("potentials.k_s", "obstacles.0.center_m") and the node's line. It reads
// typed values with defaults, checks ranges and enum choices, and rejects keys nobody asked
// for, so a typo never silently falls back to a default. Every refusal is a ConfigError:
//
//   scenario.yaml:12: key 'potentials.k_s': value '-3' is out of range; allowed: > 0
//
// Values that came from a command-line override (`--set key=value`) are reported as such:
//
//   scenario.yaml: --set potentials.kx=3: key 'potentials.kx' is not known (did you mean
//   'k_s'?); allowed: R, k_s, ...
//
// Nothing here knows about scenarios; the launcher's deployment manifests use it too.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shoal {

// A configuration value that cannot be used: where it is, what it is, and what would do.
class ConfigError : public std::runtime_error {
 public:
  struct Details {
    std::string file{};        // the input's name as given (a path or a label), never empty
    int line = 0;              // 1-based line of the offending key; 0 when unknown
    std::string key{};         // dotted key, e.g. "potentials.k_s"; empty for whole-file errors
    std::string value{};       // the offending value as written; empty when there is none
    std::string problem{};     // what is wrong, as a predicate: "is out of range"
    std::string allowed{};     // what would be accepted: "> 0"; may be empty
    std::string set_origin{};  // the `key=value` override the value came from; empty for the file
  };

  explicit ConfigError(Details details);

  const Details& details() const { return details_; }
  const std::string& file() const { return details_.file; }
  int line() const { return details_.line; }
  const std::string& key() const { return details_.key; }
  const std::string& value() const { return details_.value; }
  const std::string& problem() const { return details_.problem; }
  const std::string& allowed() const { return details_.allowed; }
  const std::string& set_origin() const { return details_.set_origin; }

 private:
  Details details_;
};

// An interval of allowed numbers, closed or open at either end; describes itself for errors.
class Range {
 public:
  Range() = default;  // any finite number
  static Range positive() { return greater_than(0.0); }
  static Range non_negative() { return at_least(0.0); }
  static Range at_least(double lo) { return Range(lo, true, kInf, true); }
  static Range greater_than(double lo) { return Range(lo, false, kInf, true); }
  static Range at_most(double hi) { return Range(-kInf, true, hi, true); }
  static Range less_than(double hi) { return Range(-kInf, true, hi, false); }
  static Range closed(double lo, double hi) { return Range(lo, true, hi, true); }
  static Range left_open(double lo, double hi) { return Range(lo, false, hi, true); }
  static Range right_open(double lo, double hi) { return Range(lo, true, hi, false); }

  // The same range with why its bounds are what they are, said when a value falls outside it
  // ("in [1, 16]; 16 is the largest swarm: ...").
  Range because(std::string reason) const {
    Range out = *this;
    out.reason_ = std::move(reason);
    return out;
  }

  bool contains(double x) const;
  // "> 0", ">= 20", "in [0, 1]", "in (0, 360]"; empty when any finite number is allowed.
  std::string describe() const;
  // What an out-of-range value is told: describe(), then the reason when there is one.
  std::string refusal() const { return reason_.empty() ? describe() : describe() + "; " + reason_; }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  Range(double lo, bool lo_closed, double hi, bool hi_closed)
      : lo_(lo), hi_(hi), lo_closed_(lo_closed), hi_closed_(hi_closed) {}
  double lo_ = -kInf;
  double hi_ = kInf;
  bool lo_closed_ = true;
  bool hi_closed_ = true;
  std::string reason_;
};

// The names an enum may take in YAML, e.g. {{"lockstep", RunMode::kLockstep}, ...}.
template <class E>
using Choices = std::span<const std::pair<std::string_view, E>>;

// The YAML name of an enum value; throws std::logic_error when the table lacks it (a bug).
template <class E>
std::string_view choice_name(E value, Choices<E> choices);

// Shortest text that reads back as exactly the same double ("0.1", "1e-05", "150").
std::string format_number(double value);

// `text` as a message may quote it: line breaks as spaces and, when longer than max_bytes, its
// first max_bytes (cut at a UTF-8 character boundary) then "…(N bytes)" with N its whole size.
// Every value, key and file name a ConfigError echoes goes through it.
std::string bounded_text(std::string_view text, std::size_t max_bytes = 80);

// Where a document came from: its name for messages, and the overrides applied to it.
struct YamlSource {
  std::string file;
  // Dotted key of every node an override wrote or created → the override's `key=value` text.
  std::map<std::string, std::string> set_origins;
};

// Applies `dotted.key=value` overrides to a YAML tree, in order, before it is read.
//
// Maps gain missing keys; a sequence element is addressed by its index (`obstacles.0.radius_m`),
// and the index one past the end appends. The value is parsed as YAML, so `3`, `lockstep`,
// `[1, 2, 3]` and `{a: 1}` all work. When a path runs through a sequence that the tree does not
// have, `fill_missing(dotted_key)` may supply it (e.g. the resolved defaults), so `--set
// comms.schedule.slots.0.length_s=4` edits the default schedule instead of replacing it with one
// slot; it returns an undefined node when it has nothing. Records every written or created key
// in `source.set_origins`. A malformed override throws ConfigError from `source.file`.
using FillMissing = std::function<YAML::Node(const std::string& dotted_key)>;
void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides,
                     YamlSource& source, const FillMissing& fill_missing = {});

// Parses YAML text; a syntax error becomes a ConfigError naming `file` and the line.
YAML::Node parse_yaml(const std::string& text, const std::string& file);
// Reads and parses a file; a directory, an unreadable file, one above kMaxYamlFileBytes or bad
// syntax becomes a ConfigError.
inline constexpr std::size_t kMaxYamlFileBytes = std::size_t{8} << 20;
YAML::Node parse_yaml_file(const std::string& path);

class YamlReader;
namespace yaml_detail {
void decode(const YamlReader& at, double& out, const Range& range);
void decode(const YamlReader& at, int& out, const Range& range);
void decode(const YamlReader& at, long& out, const Range& range);
void decode(const YamlReader& at, unsigned long& out, const Range& range);
void decode(const YamlReader& at, bool& out, const Range& range);
void decode(const YamlReader& at, std::string& out, const Range& range);
template <class T>
void decode(const YamlReader& at, std::vector<T>& out, const Range& range);
template <int N>
void decode(const YamlReader& at, Eigen::Matrix<double, N, 1>& out, const Range& range);
// "a number", "an integer", "a list of 3 numbers", ... for the `allowed` part of errors.
std::string kind_of(const double*);
std::string kind_of(const int*);
std::string kind_of(const long*);
std::string kind_of(const unsigned long*);
std::string kind_of(const bool*);
std::string kind_of(const std::string*);
template <class T>
std::string kind_of(const std::vector<T>*);
template <int N>
std::string kind_of(const Eigen::Matrix<double, N, 1>*);
std::string plural(std::string kind);  // "a number" → "numbers"
}  // namespace yaml_detail

// A position in a YAML document. Cheap to copy: copies of a map reader share the record of
// which keys were read, so finish() sees every read made through any copy.
//
// A missing key gives a reader that is not present(); it reads as its defaults and reports
// errors at the nearest enclosing key that exists. A null value (`key:` or `key: ~`) counts as
// an empty section, but as "has no value" for a value.
class YamlReader {
 public:
  // The document's root: a map of sections, or empty (null). Anything else is refused.
  YamlReader(const YAML::Node& root, std::shared_ptr<const YamlSource> source);
  YamlReader(const YAML::Node& root, std::string file);
  YamlReader(const YamlReader&) = default;
  // Rebinds to the other position. (YAML::Node's own assignment would overwrite the node this
  // reader points at, inside the document, so the defaulted one must not be used.)
  YamlReader& operator=(const YamlReader& other);

  const std::string& key() const { return key_; }  // dotted; "" at the root
  const YamlSource& source() const;
  const YAML::Node& node() const { return node_; }
  bool present() const { return node_.IsDefined(); }               // the key is in the input
  bool has_value() const { return present() && !node_.IsNull(); }  // ... and not `~`
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  // 1-based line of this key, or of the nearest enclosing key that exists; 0 if none.
  int line() const;
  // The value as written: a scalar verbatim, a collection in flow form (ConfigError bounds it).
  std::string text() const;

  // A member of this map (marks `name` as a known key). Refuses a present non-map.
  YamlReader child(std::string_view name) const;
  // A member that must be a map (section) when it is present and not null.
  YamlReader section(std::string_view name) const;
  // The elements of this sequence; empty when absent. Refuses a present non-sequence.
  std::vector<YamlReader> elements() const;
  // The reader at a dotted path below this one ("sensors.obstacle.range_m"), for errors that
  // involve several keys. Does not mark anything as known.
  YamlReader at_path(std::string_view dotted) const;
  bool has(std::string_view name) const { return child(name).has_value(); }

  // The value at `name`, or `fallback` when the key is absent. Numbers are range-checked
  // (vectors element by element) and must be finite; quoted scalars are strings, not numbers.
  template <class T>
  T read(std::string_view name, const T& fallback, const Range& range = {}) const {
    const YamlReader at = child(name);
    if (!at.present()) return fallback;
    return at.as<T>(range);
  }
  // The value at `name`, which must be there.
  template <class T>
  T require(std::string_view name, const Range& range = {}) const {
    const YamlReader at = child(name);
    if (!at.has_value()) {
      const T* none = nullptr;
      at.fail("is missing", yaml_detail::kind_of(none) + with_range(range));
    }
    return at.as<T>(range);
  }
  // The value at `name`, or nullopt when absent, null, or equal to `none_word` (e.g. "auto").
  template <class T>
  std::optional<T> read_optional(std::string_view name, const Range& range = {},
                                 std::string_view none_word = {}) const {
    const YamlReader at = child(name);
    if (!at.has_value()) return std::nullopt;
    if (!none_word.empty() && at.node_.IsScalar() && at.node_.Scalar() == none_word &&
        at.node_.Tag() != "!") {
      return std::nullopt;
    }
    return at.as<T>(range);
  }
  // One of `choices` by name, or `fallback` when absent; suggests the closest name on a typo.
  template <class E>
  E choice(std::string_view name, E fallback, Choices<E> choices) const {
    const YamlReader at = child(name);
    if (!at.present()) return fallback;
    const std::string word = at.as<std::string>();
    for (const auto& [choice_word, value] : choices) {
      if (choice_word == word) return value;
    }
    std::vector<std::string> names;
    for (const auto& choice : choices) names.emplace_back(choice.first);
    at.fail("is not one of the choices" + did_you_mean(word, names), join(names));
  }
  // This node's own value.
  template <class T>
  T as(const Range& range = {}) const {
    T out{};
    yaml_detail::decode(*this, out, range);
    return out;
  }

  // Refuses keys of this map that no read asked for (suggesting the closest known one) and
  // keys written twice. Call it once every member has been read.
  void finish() const;

  // Throws a ConfigError at this key. The value defaults to text(); pass one to override it.
  [[noreturn]] void fail(const std::string& problem, const std::string& allowed,
                         std::optional<std::string> value = std::nullopt) const;
  [[noreturn]] void fail_no_value(const std::string& problem, const std::string& allowed) const {
    fail(problem, allowed, std::string());
  }

  // Helpers shared with the decoders.
  static std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);
  static std::string join(const std::vector<std::string>& words);
  static std::string with_range(const Range& range) {
    const std::string text = range.describe();
    return text.empty() ? std::string() : " " + text;
  }

 private:
  struct Document;
  YamlReader(YAML::Node node, std::string key, YAML::Mark mark, std::shared_ptr<Document> doc);
  YamlReader lookup(std::string_view name, bool mark_known) const;
  std::vector<std::string>& known_names() const;

  YAML::Node node_;                // undefined when the key is absent
  std::string key_;                // dotted key
  YAML::Mark mark_;                // of the key itself, or of the nearest enclosing present key
  std::shared_ptr<Document> doc_;  // the source and, per map key, the names read from it
};

// ---- templates ----------------------------------------------------------------------------

template <class E>
std::string_view choice_name(E value, Choices<E> choices) {
  for (const auto& [word, choice] : choices) {
    if (choice == value) return word;
  }
  throw std::logic_error("choice_name: value missing from its table");
}

namespace yaml_detail {

template <class T>
void decode(const YamlReader& at, std::vector<T>& out, const Range& range) {
  const T* element = nullptr;
  if (!at.is_sequence()) {
    at.fail(at.has_value() ? "is not a list" : "has no value",
            "a list of " + plural(kind_of(element)) + YamlReader::with_range(range));
  }
  out.clear();
  for (const YamlReader& item : at.elements()) {
    T value{};
    decode(item, value, range);
    out.push_back(std::move(value));
  }
}

template <int N>
void decode(const YamlReader& at, Eigen::Matrix<double, N, 1>& out, const Range& range) {
  static_assert(N > 0, "fixed-size vectors only");
  const Eigen::Matrix<double, N, 1>* self = nullptr;
  if (!at.is_sequence()) {
    at.fail(at.has_value() ? "is not a list" : "has no value",
            kind_of(self) + YamlReader::with_range(range));
  }
  const std::vector<YamlReader> items = at.elements();
  if (items.size() != static_cast<std::size_t>(N)) {
    at.fail("has " + std::to_string(items.size()) + " elements",
            kind_of(self) + YamlReader::with_range(range));
  }
  for (int i = 0; i < N; ++i) decode(items[static_cast<std::size_t>(i)], out[i], range);
}

template <class T>
std::string kind_of(const std::vector<T>*) {
  const T* element = nullptr;
  return "a list of " + plural(kind_of(element));
}

template <int N>
std::string kind_of(const Eigen::Matrix<double, N, 1>*) {
  return "a list of " + std::to_string(N) + " numbers";
}

}  // namespace yaml_detail
}  // namespace shoal
