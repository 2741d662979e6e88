#pragma once
// The one JSON reader of Baustelle's documents (designs, COMPAS assemblies, plans, frames, order
// files): nlohmann's parser, behind the checks that keep it finite and its errors one line.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace baustelle {

/// The JSON document in text. Throws InputError(file, where, problem) for: arrays and objects
/// nested deeper than limits::kMaxNesting ("line L, column C"); a syntax error ("line L, column
/// C: invalid JSON: <reason>", "(the file ends early: truncated?)" at the end); a number beyond a
/// double, e.g. 1e999 (its JSON pointer: "/version: number 1e999 is not a finite double (at line
/// L, column C)"); a key given twice in an object (its pointer). Quoted input is shortened
/// (core/text.hpp abbreviated), so a 100000-digit number makes a short message.
nlohmann::json parseJsonDocument(std::string_view text, const std::string& file);

/// key escaped for a JSON pointer (RFC 6901: "~" -> "~0", "/" -> "~1").
std::string jsonPointerEscape(std::string_view key);

}  // namespace baustelle
