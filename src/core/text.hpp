#pragma once
// Checks of input text before a parser sees it: UTF-8 (every output is JSON, which cannot hold
// other bytes), the nesting depth of JSON, XML and s-expressions (limits::kMaxNesting: parsers
// recurse per level, so a deep file would overflow the stack), and places as line and column.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace baustelle {

/// Byte offset of the first byte of text that is not part of well-formed UTF-8 (overlong forms,
/// surrogates and code points above U+10FFFF are not), or nullopt.
std::optional<std::size_t> firstInvalidUtf8(std::string_view text);

/// "line L, column C" of byte offset in text (both from 1; columns count bytes).
std::string lineAndColumn(std::string_view text, std::size_t offset);

/// text itself when it has at most limits::kMaxQuoted bytes, else its start and "..." (cut at a
/// UTF-8 boundary): for quoting input in error messages.
std::string abbreviated(std::string_view text);

/// Throws InputError(file, "line L, column C", "not UTF-8 text") at the first invalid byte.
void requireUtf8(std::string_view text, const std::string& file);

/// Throws InputError(file, "line L, column C", "nested deeper than N levels") where JSON arrays
/// and objects (outside strings) first nest deeper than max_depth.
void requireJsonNesting(std::string_view text, const std::string& file, int max_depth);
/// The same for XML elements (comments, CDATA, processing instructions, the DOCTYPE and quoted
/// attribute values are skipped; a self-closing element does not nest).
void requireXmlNesting(std::string_view text, const std::string& file, int max_depth);

}  // namespace baustelle
