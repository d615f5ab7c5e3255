#include "shoal/vehicle/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

namespace shoal::vehicle::json_input {
namespace {

std::string joined(Keys keys) {
  std::string out;
  for (const std::string_view key : keys) {
    if (!out.empty()) out += ", ";
    out += key;
  }
  return out;
}

// "a string", "an array", ... for "got ..." in messages.
std::string a_type(const json& value) {
  const std::string name = value.type_name();
  const bool vowel = name.find_first_of("aeiou") == 0;
  return (vowel ? "an " : "a ") + name;
}


// Builds the DOM while keeping the path of the value being parsed, so that what the JSON
// parser itself refuses inside a value (a number that overflows a double) names its key, and
// a key given twice in one object is refused. Implements nlohmann's SAX interface.
class JsonBuilder {
 public:
  // Deeper than any valid input (4 levels) by far; bounds the work on hostile input.
  static constexpr std::size_t kMaxDepth = 32;

  json root;
  std::optional<EvalInputError> error;

  bool null() { return add(json(nullptr)); }
  bool boolean(bool value) { return add(json(value)); }
  bool number_integer(json::number_integer_t value) { return add(json(value)); }
  bool number_unsigned(json::number_unsigned_t value) { return add(json(value)); }
  bool number_float(json::number_float_t value, const json::string_t&) { return add(json(value)); }
  bool string(json::string_t& value) { return add(json(std::move(value))); }
  bool binary(json::binary_t& value) { return add(json(json::binary(std::move(value)))); }

  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(json::string_t& name) {
    Frame& frame = stack_.back();
    if (frame.container->contains(name)) {
      return refuse(child_key(frame.path, name), "given twice");
    }
    frame.key = std::move(name);
    return true;
  }

  bool parse_error(std::size_t, const std::string& last_token, const nlohmann::detail::exception& ex) {
    if (ex.id == 406) {  // out_of_range.406: a number literal beyond a double's range
      return refuse(value_path(), "must be a finite number, got " + printable(last_token.substr(0, 40)));
    }
    // "[json.exception.parse_error.101] parse error at line 1, ...": keep the part after the tag.
    std::string_view what = ex.what();
    if (const auto tag_end = what.find("] "); tag_end != std::string_view::npos) {
      what.remove_prefix(tag_end + 2);
    }
    return refuse(kInputKey, "not valid JSON: " + printable(what.substr(0, 300)));
  }

 private:
  struct Frame {
    json* container;
    std::string path;         // the container's own key path ("" for the top level)
    std::string key;          // in an object: the key of the value being parsed
    std::size_t next_index;   // in an array: the index of the value being parsed
  };

  // The key path of the value the parser is on.
  std::string value_path() const {
    if (stack_.empty()) return kInputKey;
    const Frame& frame = stack_.back();
    return frame.container->is_object() ? child_key(frame.path, frame.key)
                                        : index_key(frame.path, frame.next_index);
  }

  // Places a value in the current container (or as the root); returns where it went.
  json* place(json value) {
    if (stack_.empty()) {
      root = std::move(value);
      return &root;
    }
    Frame& frame = stack_.back();
    if (frame.container->is_array()) {
      frame.container->push_back(std::move(value));
      ++frame.next_index;
      return &frame.container->back();
    }
    json& slot = (*frame.container)[frame.key];
    slot = std::move(value);
    return &slot;
  }

  bool add(json value) {
    place(std::move(value));
    return true;
  }

  bool open(json container) {
    std::string path = stack_.empty() ? std::string() : value_path();
    if (stack_.size() >= kMaxDepth) {
      return refuse(stack_.empty() ? kInputKey : path,
                    "nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    json* placed = place(std::move(container));
    stack_.push_back(Frame{placed, std::move(path), {}, 0});
    return true;
  }

  bool close() {
    stack_.pop_back();
    return true;
  }

  bool refuse(const std::string& key, const std::string& problem) {
    if (!error) error.emplace(key, problem);
    return false;  // stops the parser
  }

  std::vector<Frame> stack_;
};

}  // namespace

[[noreturn]] void fail(const std::string& key, const std::string& problem) {
  throw EvalInputError(key, problem);
}

// Any text shown in a message, made one printable ASCII line.
std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text) out += (c >= 0x20 && c <= 0x7e) ? c : '?';
  return out;
}

// The path of a key below `parent`: `params.R`; a key that is not a plain name is quoted
// (JSON-escaped, ASCII), so a message stays one line whatever the input held.
std::string child_key(const std::string& parent, std::string_view key) {
  const bool plain = !key.empty() && key.size() <= 64 &&
                     std::all_of(key.begin(), key.end(), [](char c) {
                       return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                              (c >= '0' && c <= '9') || c == '_';
                     });
  std::string shown =
      plain ? std::string(key)
            : json(std::string(key.substr(0, 64))).dump(-1, ' ', true, json::error_handler_t::replace);
  return parent.empty() ? shown : parent + "." + shown;
}

std::string index_key(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}



void require_exact_object(const json& value, const std::string& key, Keys keys, Keys optional) {
  const std::string shown = key.empty() ? kInputKey : key;
  if (!value.is_object()) {
    fail(shown, "must be an object with the keys " + joined(keys) + ", got " + a_type(value));
  }
  for (const auto& item : value.items()) {
    const std::string& name = item.key();
    if (std::find(keys.begin(), keys.end(), name) == keys.end() &&
        std::find(optional.begin(), optional.end(), name) == optional.end()) {
      std::string allowed = joined(keys);
      if (!optional.empty()) allowed += ", and optionally " + joined(optional);
      fail(child_key(key, name), "unknown key; allowed: " + allowed);
    }
  }
  for (const std::string_view name : keys) {
    if (!value.contains(name)) fail(child_key(key, name), "missing");
  }
}

double number(const json& value, const std::string& key) {
  if (!value.is_number()) fail(key, "must be a number, got " + a_type(value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) fail(key, "must be a finite number");
  return x;
}

double number_in(const json& value, const std::string& key, const Range& range) {
  const double x = number(value, key);
  if (!range.contains(x)) fail(key, "must be " + range.describe() + ", got " + format_number(x));
  return x;
}

Eigen::Vector3d vector3(const json& value, const std::string& key) {
  if (!value.is_array()) fail(key, "must be [x, y, z] (3 numbers), got " + a_type(value));
  if (value.size() != 3) {
    fail(key, "must be [x, y, z] (3 numbers), got an array of " + std::to_string(value.size()));
  }
  Eigen::Vector3d out;
  for (std::size_t i = 0; i < 3; ++i) out(static_cast<Eigen::Index>(i)) = number(value[i], index_key(key, i));
  return out;
}

std::vector<Eigen::Vector3d> vector3_list(const json& value, const std::string& key) {
  if (!value.is_array()) {
    fail(key, "must be an array of [x, y, z] (possibly empty), got " + a_type(value));
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) out.push_back(vector3(value[i], index_key(key, i)));
  return out;
}

json parse(std::string_view text) {
  JsonBuilder builder;
  const bool ok = json::sax_parse(text.data(), text.data() + text.size(), &builder);
  if (builder.error) throw *builder.error;
  if (!ok) fail(kInputKey, "not valid JSON");  // not expected: every stop sets an error
  return std::move(builder.root);
}

Eigen::VectorXd vector_n(const json& value, const std::string& key, std::size_t n) {
  if (!value.is_array()) fail(key, "must be an array of " + std::to_string(n) + " numbers, got " + a_type(value));
  if (value.size() != n) {
    fail(key, "must be an array of " + std::to_string(n) + " numbers, got an array of " + std::to_string(value.size()));
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) out(static_cast<Eigen::Index>(i)) = number(value[i], index_key(key, i));
  return out;
}

}  // namespace shoal::vehicle::json_input
