#pragma once
// The construction problem of a design for data/domains/construction.pddl, built
// programmatically (no problem file): objects (cranes, mobiles, parts), static facts (ground,
// neighbor in both directions), the initial state (every part in stock unless already placed,
// robots free) and the goal (every part placed). Plus the ids the planner needs per part.

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "logic/grounding.hpp"
#include "logic/pddl_ast.hpp"

namespace baustelle::logic {

/// Path of the shipped domain relative to the repository root.
inline constexpr const char* kConstructionDomainPath = "data/domains/construction.pddl";

/// A design as the logic sees it: parts by index.
struct ConstructionSpec {
  std::vector<std::string> cranes = {"crane"};
  std::vector<std::string> mobiles = {"mobile"};
  std::vector<std::string> parts;               ///< object names (PDDL symbols), e.g. p0 p1 ...
  std::vector<int> ground;                      ///< indices of the ground parts
  std::vector<std::pair<int, int>> neighbours;  ///< unordered pairs of part indices
  std::vector<int> placed;                      ///< parts already placed (resume); others stocked
};

/// "p0", "p1", ... : names for n parts (design ids may not be valid PDDL symbols).
std::vector<std::string> indexedPartNames(int n, const std::string& prefix = "p");

/// The problem for spec. Throws InputError for a name that is not a PDDL symbol or a repeated
/// name, std::invalid_argument for a part index out of range or a part neighbouring itself.
Problem constructionProblem(const ConstructionSpec& spec,
                            const std::string& name = "construction-problem");

/// Atom and action ids per part in a task grounded from constructionProblem(spec) (-1 where the
/// task has none, e.g. place of a part without neighbours that is not a ground part).
struct ConstructionIndex {
  int crane = -1, mobile = -1;  ///< object ids of the first crane and the first mobile robot
  std::vector<int> part_object;
  std::vector<int> instock, lifted, placed;         ///< atom ids per part
  std::vector<int> crane_holds, mobile_holds;       ///< (holds crane p), (holds mobile p)
  std::vector<int> pick, lift_up, handover, place;  ///< action ids with the first crane/mobile
  int partOfObject(int object) const;               ///< part index of an object, or -1
  std::vector<int> object_to_part;
};

ConstructionIndex constructionIndex(const GroundTask& task, const ConstructionSpec& spec);

/// The state where exactly placed_parts are placed, all other parts are in stock and every robot
/// is free (the state after committing subgoals, e.g. on --resume).
State constructionState(const GroundTask& task, const ConstructionIndex& index,
                        std::span<const int> placed_parts);

}  // namespace baustelle::logic
