#include "logic/construction.hpp"

#include <set>
#include <stdexcept>

#include "core/error.hpp"

namespace baustelle::logic {
namespace {

bool isPddlName(const std::string& s) {
  if (s.empty() || s[0] == '?' || s[0] == ':' || s == "-") return false;
  for (char c : s) {
    if (c == '(' || c == ')' || c == ';' || static_cast<unsigned char>(c) <= ' ') return false;
  }
  return true;
}

}  // namespace

std::vector<std::string> indexedPartNames(int n, const std::string& prefix) {
  std::vector<std::string> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

Problem constructionProblem(const ConstructionSpec& spec, const std::string& name) {
  Problem p;
  p.name = name;
  p.domain = "construction";
  p.file = "<construction problem>";
  std::set<std::string> seen;
  auto add = [&](const std::string& obj, const char* type, std::size_t i) {
    const std::string where = std::string(type) + " " + std::to_string(i);
    if (!isPddlName(obj)) {
      throw InputError(p.file, where, "'" + obj + "' is not a PDDL name (use indexedPartNames)");
    }
    if (!seen.insert(obj).second) throw InputError(p.file, where, "name '" + obj + "' repeated");
    p.addObject(obj, type);
  };
  for (std::size_t i = 0; i < spec.cranes.size(); ++i) add(spec.cranes[i], "crane", i);
  for (std::size_t i = 0; i < spec.mobiles.size(); ++i) add(spec.mobiles[i], "mobile", i);
  for (std::size_t i = 0; i < spec.parts.size(); ++i) add(spec.parts[i], "part", i);

  const int n = static_cast<int>(spec.parts.size());
  auto check = [&](int i) {
    if (i < 0 || i >= n) {
      throw std::invalid_argument("constructionProblem: part index " + std::to_string(i) +
                                  " out of range");
    }
  };
  std::vector<char> placed(n, 0);
  for (int i : spec.placed) {
    check(i);
    placed[i] = 1;
  }
  for (const std::string& r : spec.cranes) p.addFact("free", {r});
  for (const std::string& r : spec.mobiles) p.addFact("free", {r});
  for (int i = 0; i < n; ++i) p.addFact(placed[i] ? "placed" : "instock", {spec.parts[i]});
  for (int i : spec.ground) {
    check(i);
    p.addFact("ground", {spec.parts[i]});
  }
  for (const auto& [a, b] : spec.neighbours) {
    check(a);
    check(b);
    if (a == b) throw std::invalid_argument("constructionProblem: part neighbouring itself");
    p.addFact("neighbor", {spec.parts[a], spec.parts[b]});
    p.addFact("neighbor", {spec.parts[b], spec.parts[a]});
  }
  for (int i = 0; i < n; ++i) p.addGoal("placed", {spec.parts[i]});
  return p;
}

int ConstructionIndex::partOfObject(int object) const {
  return object >= 0 && object < static_cast<int>(object_to_part.size()) ? object_to_part[object]
                                                                         : -1;
}

ConstructionIndex constructionIndex(const GroundTask& t, const ConstructionSpec& spec) {
  ConstructionIndex ix;
  if (!spec.cranes.empty()) ix.crane = t.objectId(spec.cranes[0]);
  if (!spec.mobiles.empty()) ix.mobile = t.objectId(spec.mobiles[0]);
  ix.object_to_part.assign(t.numObjects(), -1);
  const int n = static_cast<int>(spec.parts.size());
  auto unary = [&](const char* pred, int obj) {
    const int p = t.predicateId(pred);
    return p < 0 || obj < 0 ? -1 : t.unaryAtom(p, obj);
  };
  auto atom2 = [&](const char* pred, int a, int b) {
    const int p = t.predicateId(pred);
    const int args[2] = {a, b};
    return p < 0 || a < 0 || b < 0 ? -1 : t.atomId(p, args);
  };
  auto action = [&](const char* schema, std::initializer_list<int> args) {
    const int s = t.schemaId(schema);
    for (int a : args) {
      if (a < 0) return -1;
    }
    const std::vector<int> v(args);
    return s < 0 ? -1 : t.actionId(s, v);
  };
  for (int i = 0; i < n; ++i) {
    const int obj = t.objectId(spec.parts[i]);
    ix.part_object.push_back(obj);
    if (obj >= 0) ix.object_to_part[obj] = i;
    ix.instock.push_back(unary("instock", obj));
    ix.lifted.push_back(unary("lifted", obj));
    ix.placed.push_back(unary("placed", obj));
    ix.crane_holds.push_back(atom2("holds", ix.crane, obj));
    ix.mobile_holds.push_back(atom2("holds", ix.mobile, obj));
    ix.pick.push_back(action("pick", {ix.crane, obj}));
    ix.lift_up.push_back(action("liftUp", {ix.crane, obj}));
    ix.handover.push_back(action("handover", {ix.mobile, obj, ix.crane}));
    ix.place.push_back(action("place", {ix.mobile, obj}));
  }
  return ix;
}

State constructionState(const GroundTask& t, const ConstructionIndex& ix,
                        std::span<const int> placed_parts) {
  State s = t.initial;
  const int free_pred = t.predicateId("free");
  for (int obj = 0; obj < t.numObjects(); ++obj) {
    const int f = free_pred < 0 ? -1 : t.unaryAtom(free_pred, obj);
    if (f >= 0) s.set(f);
  }
  for (int x = 0; x < t.numAtoms(); ++x) {
    const std::string& pred = t.predicate_names[t.atom_predicate[x]];
    if (pred == "holds" || pred == "lifted") s.reset(x);
  }
  for (std::size_t i = 0; i < ix.part_object.size(); ++i) {
    if (ix.instock[i] >= 0) s.set(ix.instock[i]);
    if (ix.placed[i] >= 0) s.reset(ix.placed[i]);
  }
  for (int i : placed_parts) {
    if (i < 0 || i >= static_cast<int>(ix.part_object.size())) {
      throw std::invalid_argument("constructionState: part index out of range");
    }
    if (ix.instock[i] >= 0) s.reset(ix.instock[i]);
    if (ix.placed[i] < 0) throw std::invalid_argument("constructionState: no placed atom");
    s.set(ix.placed[i]);
  }
  return s;
}

}  // namespace baustelle::logic
