#include "shoal/common/yaml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace shoal {
namespace {

// Every part of the message is bounded, so no input, however large, makes a large message
// (a 50 MB `name` once gave a 52 MB line). The problem and the allowed values are the
// program's own words, which may quote a few names; they get a wider bound.
std::string compose_message(const ConfigError::Details& d) {
  constexpr std::size_t kWordsMax = 600;
  std::string out = bounded_text(d.file);
  if (!d.set_origin.empty()) {
    out += ": --set " + bounded_text(d.set_origin);
  } else if (d.line > 0) {
    out += ":" + std::to_string(d.line);
  }
  out += ":";
  if (!d.key.empty()) {
    out += " key '" + bounded_text(d.key) + "'";
    if (!d.value.empty()) out += ": value '" + bounded_text(d.value) + "'";
  } else if (!d.value.empty()) {
    out += " value '" + bounded_text(d.value) + "'";
  }
  out += " " + bounded_text(d.problem, kWordsMax);
  if (!d.allowed.empty()) out += "; allowed: " + bounded_text(d.allowed, kWordsMax);
  return out;
}

std::vector<std::string> split_key(std::string_view dotted) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = dotted.find('.', start);
    parts.emplace_back(
        dotted.substr(start, dot == std::string_view::npos ? dotted.npos : dot - start));
    if (dot == std::string_view::npos) return parts;
    start = dot + 1;
  }
}

std::optional<std::size_t> parse_index(std::string_view text) {
  std::size_t index = 0;
  if (text.empty()) return std::nullopt;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return index;
}

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// An override that cannot be applied, reported as coming from it.
[[noreturn]] void refuse_override(const YamlSource& source, const std::string& text,
                                  const std::string& key, const std::string& problem,
                                  const std::string& allowed) {
  throw ConfigError({.file = source.file,
                     .key = key,
                     .problem = problem,
                     .allowed = allowed,
                     .set_origin = text});
}

enum class Parsed { kOk, kNotInteger, kTooLarge };

// Integers as YAML writes them: decimal with an optional sign, or 0x / 0o prefixed.
template <class Int>
Parsed parse_integer(std::string_view text, Int& out) {
  bool negative = false;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) base = 16;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'o' || text[1] == 'O')) base = 8;
  if (base != 10) text.remove_prefix(2);
  if (text.empty() || text[0] == '+' || text[0] == '-') return Parsed::kNotInteger;
  // Parse the magnitude wide enough for either sign, then check it fits.
  unsigned long long magnitude = 0;
  const auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), magnitude, base);
  if (end != text.data() + text.size()) return Parsed::kNotInteger;
  if (error == std::errc::result_out_of_range) return Parsed::kTooLarge;
  if (error != std::errc()) return Parsed::kNotInteger;
  if (negative) {
    if constexpr (std::is_unsigned_v<Int>) {
      if (magnitude != 0) return Parsed::kNotInteger;
      out = 0;
      return Parsed::kOk;
    } else {
      const unsigned long long limit =
          static_cast<unsigned long long>(std::numeric_limits<Int>::max()) + 1ULL;
      if (magnitude > limit) return Parsed::kTooLarge;
      out = magnitude == limit ? std::numeric_limits<Int>::min()
                               : static_cast<Int>(-static_cast<long long>(magnitude));
      return Parsed::kOk;
    }
  }
  if (magnitude > static_cast<unsigned long long>(std::numeric_limits<Int>::max())) {
    return Parsed::kTooLarge;
  }
  out = static_cast<Int>(magnitude);
  return Parsed::kOk;
}

template <class Int>
void decode_integer(const YamlReader& at, Int& out, const Range& range, const char* kind) {
  const std::string allowed = std::string(kind) + YamlReader::with_range(range);
  if (!at.has_value()) at.fail("has no value", allowed);
  if (!at.node().IsScalar()) at.fail("is not an integer", allowed);
  if (at.node().Tag() == "!") at.fail("is a quoted string, not an integer", allowed);
  switch (parse_integer(at.node().Scalar(), out)) {
    case Parsed::kOk:
      break;
    case Parsed::kNotInteger:
      at.fail(std::is_unsigned_v<Int> ? "is not a non-negative integer" : "is not an integer",
              allowed);
    case Parsed::kTooLarge:
      at.fail("is too large", allowed + " (from " +
                                  std::to_string(std::numeric_limits<Int>::min()) + " to " +
                                  std::to_string(std::numeric_limits<Int>::max()) + ")");
  }
  if (!range.contains(static_cast<double>(out))) at.fail("is out of range", range.refusal());
}

}  // namespace

// ---- messages ------------------------------------------------------------------------------

std::string bounded_text(std::string_view text, std::size_t max_bytes) {
  std::string out;
  if (text.size() <= max_bytes) {
    out = text;
  } else {
    // Cut before a UTF-8 continuation byte (10xxxxxx) never lands inside a character.
    std::size_t cut = max_bytes;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
    out = std::string(text.substr(0, cut)) + "…(" + std::to_string(text.size()) + " bytes)";
  }
  std::replace(out.begin(), out.end(), '\n', ' ');
  std::replace(out.begin(), out.end(), '\r', ' ');
  return out;
}

// ---- ConfigError ---------------------------------------------------------------------------

ConfigError::ConfigError(Details details)
    : std::runtime_error(compose_message(details)), details_(std::move(details)) {}

// ---- Range ---------------------------------------------------------------------------------

bool Range::contains(double x) const {
  if (std::isnan(x)) return false;
  const bool above = lo_closed_ ? x >= lo_ : x > lo_;
  const bool below = hi_closed_ ? x <= hi_ : x < hi_;
  return above && below;
}

std::string Range::describe() const {
  const bool has_lo = lo_ > -kInf;
  const bool has_hi = hi_ < kInf;
  if (has_lo && has_hi) {
    return std::string("in ") + (lo_closed_ ? "[" : "(") + format_number(lo_) + ", " +
           format_number(hi_) + (hi_closed_ ? "]" : ")");
  }
  if (has_lo) return (lo_closed_ ? ">= " : "> ") + format_number(lo_);
  if (has_hi) return (hi_closed_ ? "<= " : "< ") + format_number(hi_);
  return {};
}

std::string format_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// ---- parsing ------------------------------------------------------------------------------

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    throw ConfigError({.file = file,
                       .line = error.mark.line >= 0 ? error.mark.line + 1 : 0,
                       .problem = "the file is not valid YAML (" + error.msg + ")"});
  }
}

YAML::Node parse_yaml_file(const std::string& path) {
  const auto refuse = [&path](const std::string& problem) {
    throw ConfigError({.file = path, .problem = problem});
  };
  // A directory opens as a stream that reads nothing, which would pass for an empty file.
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) refuse("is a directory, not a YAML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(std::string("the file cannot be read (") + std::strerror(errno) + ")");
  // Bounded, so /dev/zero or a stray huge file is refused instead of filling the memory.
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= kMaxYamlFileBytes && in.read(chunk, sizeof chunk).gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) refuse(std::string("the file cannot be read (") + std::strerror(errno) + ")");
  if (text.size() > kMaxYamlFileBytes) {
    refuse("is larger than " + std::to_string(kMaxYamlFileBytes >> 20) + " MiB, too large for a configuration file");
  }
  return parse_yaml(text, path);
}

// ---- overrides ----------------------------------------------------------------------------

void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides,
                     YamlSource& source, const FillMissing& fill_missing) {
  for (const std::string& text : overrides) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos || equals == 0) {
      refuse_override(source, text, "", "is not an override",
                      "dotted.key=value, e.g. potentials.k_s=9");
    }
    const std::string key = text.substr(0, equals);
    const std::vector<std::string> segments = split_key(key);
    for (const std::string& segment : segments) {
      if (segment.empty()) {
        refuse_override(source, text, key, "has an empty part",
                        "dotted.key=value, e.g. run.tick_s=0.01");
      }
    }
    YAML::Node value;
    try {
      value = YAML::Load(text.substr(equals + 1));
    } catch (const YAML::ParserException& error) {
      refuse_override(source, text, key, "has a value that is not valid YAML (" + error.msg + ")",
                      "a YAML scalar, [list] or {map}");
    }
    if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);

    YAML::Node current;
    current.reset(root);
    std::string path;
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const std::string& segment = segments[i];
      const std::string child_path = path.empty() ? segment : path + "." + segment;
      const bool last = i + 1 == segments.size();
      YAML::Node next;
      bool created = false;
      if (current.IsSequence()) {
        const std::optional<std::size_t> index = parse_index(segment);
        const std::size_t size = current.size();
        if (!index) {
          refuse_override(source, text, child_path, "does not index the list '" + path + "'",
                          "an element index from 0 to " + std::to_string(size));
        }
        if (*index > size) {
          refuse_override(
              source, text, child_path,
              "is past the end of the list '" + path + "' (" + std::to_string(size) + " elements)",
              "an element index from 0 to " + std::to_string(size) + " (" + std::to_string(size) +
                  " appends)");
        }
        if (*index == size) {
          current.push_back(YAML::Node(YAML::NodeType::Null));
          created = true;
        }
        next.reset(current[*index]);
      } else if (current.IsMap()) {
        const YAML::Node& lookup_only = current;  // const access does not create the key
        created = !lookup_only[segment].IsDefined();
        next.reset(current[segment]);
      } else {
        refuse_override(source, text, child_path,
                        "is inside '" + path + "', which is a value, not a section",
                        "a key of a section or an index of a list");
      }

      if (last) {
        next = value;
        source.set_origins[child_path] = text;
      } else if (created || next.IsNull()) {
        // A missing list is taken from `fill_missing` (the resolved defaults) so that one
        // element can be edited; a missing section starts empty.
        if (parse_index(segments[i + 1])) {
          const YAML::Node filled = fill_missing ? fill_missing(child_path) : YAML::Node();
          next = filled.IsSequence() ? YAML::Clone(filled) : YAML::Node(YAML::NodeType::Sequence);
        } else {
          next = YAML::Node(YAML::NodeType::Map);
        }
        source.set_origins[child_path] = text;
      }
      current.reset(next);
      path = child_path;
    }
  }
}

// ---- YamlReader ---------------------------------------------------------------------------

struct YamlReader::Document {
  std::shared_ptr<const YamlSource> source;
  // Per dotted key of a map: the member names read so far, in the order first read.
  std::map<std::string, std::vector<std::string>, std::less<>> known;
};

YamlReader::YamlReader(const YAML::Node& root, std::shared_ptr<const YamlSource> source)
    : node_(root), mark_(YAML::Mark::null_mark()), doc_(std::make_shared<Document>()) {
  // The root has no key of its own: errors at missing top-level keys carry no line.
  doc_->source = std::move(source);
  if (has_value() && !node_.IsMap()) {
    fail("is not a map of sections", "a YAML map (`key: value` lines)", std::string());
  }
}

YamlReader::YamlReader(const YAML::Node& root, std::string file)
    : YamlReader(root, std::make_shared<const YamlSource>(YamlSource{std::move(file), {}})) {}

YamlReader::YamlReader(YAML::Node node, std::string key, YAML::Mark mark,
                       std::shared_ptr<Document> doc)
    : node_(std::move(node)), key_(std::move(key)), mark_(mark), doc_(std::move(doc)) {}

YamlReader& YamlReader::operator=(const YamlReader& other) {
  node_.reset(other.node_);
  key_ = other.key_;
  mark_ = other.mark_;
  doc_ = other.doc_;
  return *this;
}

const YamlSource& YamlReader::source() const { return *doc_->source; }

int YamlReader::line() const { return mark_.line >= 0 ? mark_.line + 1 : 0; }

std::string YamlReader::text() const {
  if (!has_value()) return {};
  if (node_.IsScalar()) return node_.Scalar();
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node_;
  return out.c_str();
}

std::vector<std::string>& YamlReader::known_names() const {
  return doc_->known[key_];  // created empty on first use
}

YamlReader YamlReader::lookup(std::string_view name, bool mark_known) const {
  const std::string key = key_.empty() ? std::string(name) : key_ + "." + std::string(name);
  if (has_value() && !node_.IsMap()) {
    fail("is not a section", "a map of keys (`" + std::string(name) + ": ...`)");
  }
  if (mark_known) {
    std::vector<std::string>& known = known_names();
    if (std::find(known.begin(), known.end(), name) == known.end()) known.emplace_back(name);
  }
  if (has_value()) {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (it->first.IsScalar() && it->first.Scalar() == name) {
        YAML::Mark mark = it->first.Mark();
        if (mark.line < 0) mark = mark_;
        return YamlReader(it->second, key, mark, doc_);
      }
    }
  }
  return YamlReader(YAML::Node(YAML::NodeType::Undefined), key, mark_, doc_);
}

YamlReader YamlReader::child(std::string_view name) const { return lookup(name, true); }

YamlReader YamlReader::section(std::string_view name) const {
  YamlReader at = child(name);
  if (at.has_value() && !at.is_map()) at.fail("is not a section", "a map of keys");
  return at;
}

std::vector<YamlReader> YamlReader::elements() const {
  std::vector<YamlReader> items;
  if (!has_value()) return items;
  if (!node_.IsSequence()) fail("is not a list", "a YAML list ([a, b] or `- a` lines)");
  items.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) {
    const YAML::Node element = node_[i];
    YAML::Mark mark = element.Mark();
    if (mark.line < 0 || element.IsNull()) mark = mark_;
    items.push_back(YamlReader(element, key_ + "." + std::to_string(i), mark, doc_));
  }
  return items;
}

YamlReader YamlReader::at_path(std::string_view dotted) const {
  YamlReader at = *this;
  for (const std::string& part : split_key(dotted)) {
    if (at.is_sequence()) {
      const std::optional<std::size_t> index = parse_index(part);
      const std::string key = at.key_ + "." + part;
      if (index && *index < at.node_.size()) {
        at = at.elements()[*index];
      } else {
        at = YamlReader(YAML::Node(YAML::NodeType::Undefined), key, at.mark_, doc_);
      }
    } else if (at.has_value() && !at.is_map()) {
      at = YamlReader(YAML::Node(YAML::NodeType::Undefined), at.key_ + "." + part, at.mark_, doc_);
    } else {
      at = at.lookup(part, false);
    }
  }
  return at;
}

void YamlReader::finish() const {
  if (!has_value() || !node_.IsMap()) return;
  const std::vector<std::string>& known = known_names();
  std::vector<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string name = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
    YAML::Mark mark = it->first.Mark();
    if (mark.line < 0) mark = mark_;
    const YamlReader at(it->second, key_.empty() ? name : key_ + "." + name, mark, doc_);
    if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
      at.fail_no_value("is written twice", "each key once per section");
    }
    seen.push_back(name);
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      at.fail_no_value("is not known" + did_you_mean(name, known), join(known));
    }
  }
}

void YamlReader::fail(const std::string& problem, const std::string& allowed,
                      std::optional<std::string> value) const {
  ConfigError::Details details{.file = doc_->source->file,
                               .line = line(),
                               .key = key_,
                               .value = value ? *value : text(),
                               .problem = problem,
                               .allowed = allowed};
  // A value written (or created) by an override is reported as coming from it.
  const auto& origins = doc_->source->set_origins;
  for (std::string prefix = key_; !prefix.empty();) {
    if (const auto found = origins.find(prefix); found != origins.end()) {
      details.set_origin = found->second;
      details.line = 0;
      break;
    }
    const std::size_t dot = prefix.rfind('.');
    prefix = dot == std::string::npos ? std::string() : prefix.substr(0, dot);
  }
  throw ConfigError(std::move(details));
}

std::string YamlReader::did_you_mean(const std::string& word,
                                     const std::vector<std::string>& known) {
  const std::string target = lower(word);
  const std::size_t limit = std::max<std::size_t>(2, target.size() / 3);
  const std::string* best = nullptr;
  std::size_t best_distance = limit + 1;
  for (const std::string& candidate : known) {
    const std::size_t distance = edit_distance(target, lower(candidate));
    if (distance < best_distance) {
      best = &candidate;
      best_distance = distance;
    }
  }
  return best ? " (did you mean '" + *best + "'?)" : std::string();
}

std::string YamlReader::join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& word : words) out += (out.empty() ? "" : ", ") + word;
  return out.empty() ? std::string("no keys here") : out;
}

// ---- decoders -----------------------------------------------------------------------------

namespace yaml_detail {

void decode(const YamlReader& at, double& out, const Range& range) {
  const std::string allowed = "a number" + YamlReader::with_range(range);
  if (!at.has_value()) at.fail("has no value", allowed);
  if (!at.node().IsScalar()) at.fail("is not a number", allowed);
  if (at.node().Tag() == "!") at.fail("is a quoted string, not a number", allowed);
  std::string_view text = at.node().Scalar();
  if (!text.empty() && text[0] == '+') text.remove_prefix(1);
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) {
    at.fail("is not a number", allowed);
  }
  if (!std::isfinite(out)) at.fail("is not a finite number", allowed);
  if (!range.contains(out)) at.fail("is out of range", range.refusal());
}

void decode(const YamlReader& at, int& out, const Range& range) {
  decode_integer(at, out, range, "an integer");
}
void decode(const YamlReader& at, long& out, const Range& range) {
  decode_integer(at, out, range, "an integer");
}
void decode(const YamlReader& at, unsigned long& out, const Range& range) {
  decode_integer(at, out, range, "a non-negative integer");
}

void decode(const YamlReader& at, bool& out, const Range&) {
  static constexpr std::pair<std::string_view, bool> kWords[] = {
      {"true", true}, {"false", false}, {"yes", true}, {"no", false}, {"on", true}, {"off", false}};
  const std::string allowed = "true or false";
  if (!at.has_value()) at.fail("has no value", allowed);
  if (!at.node().IsScalar() || at.node().Tag() == "!") at.fail("is not a boolean", allowed);
  const std::string word = lower(at.node().Scalar());
  for (const auto& [text, value] : kWords) {
    if (word == text) {
      out = value;
      return;
    }
  }
  at.fail("is not a boolean", allowed);
}

void decode(const YamlReader& at, std::string& out, const Range&) {
  if (!at.has_value()) at.fail("has no value", "a string");
  if (!at.node().IsScalar()) at.fail("is not a string", "a string");
  out = at.node().Scalar();
}

std::string kind_of(const double*) { return "a number"; }
std::string kind_of(const int*) { return "an integer"; }
std::string kind_of(const long*) { return "an integer"; }
std::string kind_of(const unsigned long*) { return "a non-negative integer"; }
std::string kind_of(const bool*) { return "a boolean"; }
std::string kind_of(const std::string*) { return "a string"; }

std::string plural(std::string kind) {
  if (kind.rfind("a list", 0) == 0) return "lists" + kind.substr(6);
  if (kind.rfind("an ", 0) == 0) kind = kind.substr(3);
  if (kind.rfind("a ", 0) == 0) kind = kind.substr(2);
  return kind + "s";
}

}  // namespace yaml_detail
}  // namespace shoal
