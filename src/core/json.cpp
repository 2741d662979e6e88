#include "core/json.hpp"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"

namespace baustelle {

namespace {

using nlohmann::json;

// nlohmann's message with the token after "last read: '" shortened (core/text.hpp abbreviated).
std::string shortenLastRead(const std::string& what) {
  const std::string marker = "last read: '";
  const std::size_t at = what.find(marker);
  if (at == std::string::npos) return what;
  const std::size_t begin = at + marker.size();
  const std::size_t end = what.rfind('\'');
  if (end == std::string::npos || end < begin) return what;
  return what.substr(0, begin) + abbreviated(std::string_view(what).substr(begin, end - begin)) +
         what.substr(end);
}

// Builds the DOM like nlohmann's own parser but knows the JSON path of the value being read, so
// a number overflow or a duplicate key can be reported where it is.
class PathTrackingBuilder {
 public:
  PathTrackingBuilder(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  json root;

  bool null() { return add(json(nullptr)); }
  bool boolean(bool b) { return add(json(b)); }
  bool number_integer(json::number_integer_t v) { return add(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return add(json(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) { return add(json(v)); }
  bool string(json::string_t& s) { return add(json(std::move(s))); }
  bool binary(json::binary_t&) { return add(json(nullptr)); }
  bool start_object(std::size_t) { return open(json::object(), false); }
  bool start_array(std::size_t) { return open(json::array(), true); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& k) {
    Frame& top = stack_.back();
    if (top.value->contains(k)) {
      throw InputError(file_, containerPath() + "/" + jsonPointerEscape(k),
                       fmt::format("duplicate key \"{}\"", k));
    }
    top.key = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) {
    const size_t at = std::min(position, text_.size());
    if (ex.id == 406) {  // out_of_range: number overflow
      throw InputError(
          file_, path(),
          fmt::format("number {} is not a finite double (at {})", abbreviated(last_token),
                      lineAndColumn(text_, at >= last_token.size() ? at - last_token.size() : 0)));
    }
    std::string what = shortenLastRead(ex.what());
    // Drop "[json.exception.parse_error.101] parse error at line 1, column 2: ".
    if (const size_t bracket = what.find("] "); bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    if (what.rfind("parse error", 0) == 0) {
      if (const size_t colon = what.find(": "); colon != std::string::npos) {
        what = what.substr(colon + 2);
      }
    }
    const bool at_end = position >= text_.size();
    throw InputError(
        file_, lineAndColumn(text_, at > 0 ? at - 1 : 0),
        "invalid JSON: " + what + (at_end ? " (the file ends early: truncated?)" : ""));
  }

 private:
  struct Frame {
    json* value;
    bool array;
    size_t count = 0;   // elements so far (arrays)
    std::string key;    // last key (objects)
    std::string child;  // path component of the open child container
  };

  std::string component(const Frame& f) const {
    return f.array ? std::to_string(f.count) : jsonPointerEscape(f.key);
  }
  // Path of the innermost open container.
  std::string containerPath() const {
    std::string p;
    for (size_t i = 0; i + 1 < stack_.size(); ++i) p.append("/").append(stack_[i].child);
    return p;
  }
  // Path of the value being read.
  std::string path() const {
    std::string p;
    // Appending piecewise: GCC 12 -O3 warns (-Wrestrict, a false positive) on "/" + string.
    for (size_t i = 0; i + 1 < stack_.size(); ++i) p.append("/").append(stack_[i].child);
    if (!stack_.empty()) p.append("/").append(component(stack_.back()));
    return p;
  }
  // Inserts v into the open container (or makes it the root); returns where it went.
  json* insert(json v) {
    if (stack_.empty()) {
      root = std::move(v);
      return &root;
    }
    Frame& top = stack_.back();
    if (top.array) {
      top.value->push_back(std::move(v));
      ++top.count;
      return &top.value->back();
    }
    json& slot = (*top.value)[top.key];
    slot = std::move(v);
    return &slot;
  }
  bool add(json v) {
    insert(std::move(v));
    return true;
  }
  bool open(json container, bool array) {
    if (!stack_.empty()) stack_.back().child = component(stack_.back());
    // Pointers stay valid: a container only grows while it is the top of the stack.
    json* slot = insert(std::move(container));
    stack_.push_back(Frame{slot, array, 0, {}, {}});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  std::string_view text_;
  const std::string& file_;
  std::vector<Frame> stack_;
};

}  // namespace

std::string jsonPointerEscape(std::string_view key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

json parseJsonDocument(std::string_view text, const std::string& file) {
  requireJsonNesting(text, file, limits::kMaxNesting);
  PathTrackingBuilder builder(text, file);
  json::sax_parse(text, &builder);
  return std::move(builder.root);
}

}  // namespace baustelle
