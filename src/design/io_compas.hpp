#pragma once
// Writing COMPAS data: a design as the compas_assembly `Assembly` that io_compas.cpp reads
// (docs/design-format.md "Writing COMPAS"), for `baustelle export PLAN --compas` and anything
// else that hands a design back to COMPAS. The layout mirrors what compas 1.x `json_dump` wrote
// for compas_cra's samples (tests/data/compas): {"dtype", "data", "guid"} envelopes, an Assembly
// whose "graph" is a compas Graph with one node per block, each node's "block" a
// compas_assembly Block (compas Mesh data) in world coordinates.
//
// The reader stays the one in io_compas.cpp: loadDesign of the written data gives the same
// blocks (same keys, vertices to the last bit), so a user can map every block back.

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/design.hpp"

namespace baustelle {

/// The node key of each part in a written assembly, in design order: the part's id when every
/// id of the design is a whole number written canonically ("0", "17"; a design read from COMPAS
/// keeps its block keys), else the part's index in the design ("0", "1", ...; the id then goes
/// into the node's "part" attribute). COMPAS 1.x reads graph keys with Python's literal_eval, so
/// a key must be an integer literal: "P000" would not load.
std::vector<std::string> compasNodeKeys(const Design& design);

/// A GUID in the layout of a random (version 4) UUID, "xxxxxxxx-xxxx-4xxx-yxxx-xxxxxxxxxxxx",
/// derived from seed by FNV-1a, so that exporting the same thing twice gives the same bytes.
std::string compasGuid(std::string_view seed);

/// The COMPAS serialisation envelope {"dtype": dtype, "data": data, "guid": compasGuid(seed)}.
nlohmann::json compasEnvelope(std::string_view dtype, nlohmann::json data,
                              std::string_view guid_seed);

/// What a caller adds to the assembly beyond the blocks.
struct CompasAssemblyExtras {
  /// Merged into the Assembly's "attributes" (which hold "name": the design's name).
  nlohmann::json attributes = nlohmann::json::object();
  /// Added to the graph's "default_node_attributes" (which hold "block": null, "is_support":
  /// false, "part": null, "mass": null).
  nlohmann::json node_defaults = nlohmann::json::object();
  /// Empty, or one object per part (design order) merged into its node's attributes.
  std::vector<nlohmann::json> node_attributes;
  /// Seed of the GUIDs (compasGuid(guid_seed + "/...")); a design hash makes them unique.
  std::string guid_seed;
};

/// The design as compas_assembly Assembly data ("compas_assembly.datastructures/Assembly"): per
/// part a graph node keyed by compasNodeKeys, with "block" (a "compas_assembly.datastructures/
/// Block": the part's exact surface, Part::geometry, its vertices at the target pose in world
/// coordinates, its faces counter-clockwise from outside; a non-convex part's closed mesh, not
/// its hull), "is_support" (Part::ground), "part" (the id) and "mass" (kg; the importer does not
/// read it: it computes masses from LoadOptions::density); one graph edge per pair of parts
/// with an interface (no attributes: the contact polygons are not written). Throws
/// std::invalid_argument when extras.node_attributes is neither empty nor one object per part.
nlohmann::json compasAssemblyJson(const Design& design, const CompasAssemblyExtras& extras = {});

}  // namespace baustelle
