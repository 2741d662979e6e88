#include "core/text.hpp"

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/limits.hpp"

namespace baustelle {

std::optional<std::size_t> firstInvalidUtf8(std::string_view text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    // Lead byte: the sequence's length and the range of its second byte (RFC 3629, table 3-7 of
    // the Unicode standard), which excludes overlong forms, surrogates and > U+10FFFF.
    std::size_t length = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + length > n) return i;
    if (s[i + 1] < lo || s[i + 1] > hi) return i;
    for (std::size_t k = 2; k < length; ++k)
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    i += length;
  }
  return std::nullopt;
}

std::string lineAndColumn(std::string_view text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return fmt::format("line {}, column {}", line, column);
}

std::string abbreviated(std::string_view text) {
  if (text.size() <= limits::kMaxQuoted) return std::string(text);
  std::size_t cut = limits::kMaxQuoted;
  // Back to a UTF-8 lead byte, so the message stays UTF-8.
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return fmt::format("{}... ({} bytes)", text.substr(0, cut), text.size());
}

void requireUtf8(std::string_view text, const std::string& file) {
  if (const auto bad = firstInvalidUtf8(text))
    throw InputError(file, lineAndColumn(text, *bad), "not UTF-8 text");
}

namespace {

[[noreturn]] void tooDeep(std::string_view text, std::size_t offset, const std::string& file,
                          int max_depth, const char* what) {
  throw InputError(file, lineAndColumn(text, offset),
                   fmt::format("{} nested deeper than {} levels", what, max_depth));
}

}  // namespace

void requireJsonNesting(std::string_view text, const std::string& file, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) tooDeep(text, i, file, max_depth, "arrays and objects");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

void requireXmlNesting(std::string_view text, const std::string& file, int max_depth) {
  const std::size_t n = text.size();
  // Index just past the first `end` at or after from (n when there is none).
  auto skipPast = [&](std::size_t from, std::string_view end) {
    const std::size_t at = text.find(end, from);
    return at == std::string_view::npos ? n : at + end.size();
  };
  int depth = 0;
  std::size_t i = 0;
  while (i < n) {
    if (text[i] != '<') {
      ++i;
      continue;
    }
    const std::string_view rest = text.substr(i);
    if (rest.starts_with("<!--")) {
      i = skipPast(i + 4, "-->");
    } else if (rest.starts_with("<![CDATA[")) {
      i = skipPast(i + 9, "]]>");
    } else if (rest.starts_with("<?")) {
      i = skipPast(i + 2, "?>");
    } else if (rest.starts_with("<!")) {  // DOCTYPE, with its internal subset in [ ]
      int brackets = 0;
      for (i += 2; i < n; ++i) {
        if (text[i] == '[') ++brackets;
        if (text[i] == ']') --brackets;
        if (text[i] == '>' && brackets <= 0) break;
      }
      ++i;
    } else if (rest.starts_with("</")) {
      if (depth > 0) --depth;
      i = skipPast(i + 2, ">");
    } else {
      const std::size_t open = i;
      char quote = 0;
      bool self_closing = false;
      for (++i; i < n; ++i) {
        const char c = text[i];
        if (quote) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          self_closing = text[i - 1] == '/';
          break;
        }
      }
      ++i;
      if (!self_closing && ++depth > max_depth) tooDeep(text, open, file, max_depth, "elements");
    }
  }
}

}  // namespace baustelle
