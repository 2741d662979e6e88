#pragma once
// The content hash that plan files record for their inputs (design, URDFs).

#include <string>
#include <string_view>

namespace baustelle {

/// 64-bit FNV-1a of text as "fnv1a64:<16 hex digits>" (docs/plan-format.md: the design and URDF
/// hashes of a plan).
std::string fnv1a64(std::string_view text);

}  // namespace baustelle
