#include "komo/skeleton.hpp"

#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace baustelle::komo {

const char* actionName(ActionKind kind) {
  switch (kind) {
    case ActionKind::kPick:
      return "pick";
    case ActionKind::kLiftUp:
      return "liftUp";
    case ActionKind::kHandover:
      return "handover";
    case ActionKind::kPlace:
      return "place";
  }
  return "?";
}

std::vector<PartSchedule> analyseSkeleton(const Skeleton& skeleton) {
  std::vector<PartSchedule> out;
  const auto find = [&](int part) -> PartSchedule& {
    for (PartSchedule& s : out)
      if (s.part == part) return s;
    out.push_back(PartSchedule{});
    out.back().part = part;
    return out.back();
  };
  int crane_holds = -1, mobile_holds = -1;
  for (int k = 0; k < static_cast<int>(skeleton.size()); ++k) {
    const Action& a = skeleton[k];
    if (a.part < 0) throw std::invalid_argument(fmt::format("skeleton action {}: no part", k));
    PartSchedule& s = find(a.part);
    const auto fail = [&](const char* why) {
      throw std::invalid_argument(
          fmt::format("skeleton action {} ({} part {}): {}", k, actionName(a.kind), a.part, why));
    };
    switch (a.kind) {
      case ActionKind::kPick:
        if (s.pick >= 0) fail("the part is picked twice");
        if (crane_holds >= 0) fail("the crane already holds a part");
        s.pick = k;
        crane_holds = a.part;
        break;
      case ActionKind::kLiftUp:
        if (s.pick < 0 || s.handover >= 0 || s.lift >= 0)
          fail("liftUp must follow pick, once, before handover");
        s.lift = k;
        break;
      case ActionKind::kHandover:
        if (crane_holds != a.part) fail("the crane does not hold the part");
        if (mobile_holds >= 0) fail("the mobile robot already holds a part");
        s.handover = k;
        crane_holds = -1;
        mobile_holds = a.part;
        break;
      case ActionKind::kPlace:
        if (mobile_holds != a.part) fail("the mobile robot does not hold the part");
        s.place = k;
        mobile_holds = -1;
        break;
    }
  }
  for (const PartSchedule& s : out)
    if (s.place < 0)
      throw std::invalid_argument(fmt::format("skeleton: part {} is never placed", s.part));
  int g = 0;
  for (PartSchedule& s : out) {
    s.crane_grasp = g++;
    s.mobile_grasp = g++;
  }
  return out;
}

Skeleton sequentialSkeleton(const std::vector<int>& parts) {
  Skeleton s;
  for (const int p : parts) {
    s.push_back({ActionKind::kPick, p});
    s.push_back({ActionKind::kLiftUp, p});
    s.push_back({ActionKind::kHandover, p});
    s.push_back({ActionKind::kPlace, p});
  }
  return s;
}

std::string formatSkeleton(const Skeleton& skeleton, const Design& design) {
  std::string out;
  for (const Action& a : skeleton) {
    if (!out.empty()) out += ' ';
    const std::string& id = design.parts.at(a.part).id;
    switch (a.kind) {
      case ActionKind::kPick:
      case ActionKind::kLiftUp:
        out += fmt::format("({} crane {})", actionName(a.kind), id);
        break;
      case ActionKind::kHandover:
        out += fmt::format("(handover mobile {} crane)", id);
        break;
      case ActionKind::kPlace:
        out += fmt::format("(place mobile {})", id);
        break;
    }
  }
  return out;
}

Skeleton parseSkeleton(const std::string& text, const Design& design) {
  Skeleton out;
  std::string cleaned = text;
  for (char& c : cleaned)
    if (c == '(' || c == ')') c = ' ';
  std::istringstream in(cleaned);
  std::string word;
  // Tokens come in groups: an action name, then robot names and one part id.
  std::vector<std::string> tokens;
  while (in >> word) tokens.push_back(word);
  for (std::size_t i = 0; i < tokens.size();) {
    const std::string& name = tokens[i];
    ActionKind kind;
    std::size_t args;
    if (name == "pick" || name == "liftUp") {
      kind = name == "pick" ? ActionKind::kPick : ActionKind::kLiftUp;
      args = 2;
    } else if (name == "handover") {
      kind = ActionKind::kHandover;
      args = 3;
    } else if (name == "place") {
      kind = ActionKind::kPlace;
      args = 2;
    } else {
      throw std::invalid_argument(fmt::format("skeleton: unknown action '{}'", name));
    }
    if (i + args >= tokens.size())
      throw std::invalid_argument(fmt::format("skeleton: '{}' lacks arguments", name));
    // The part is the second argument in every action of the construction domain.
    const std::string& id = tokens[i + 2];
    const int part = design.indexOf(id);
    if (part < 0) throw std::invalid_argument(fmt::format("skeleton: unknown part '{}'", id));
    out.push_back({kind, part});
    i += args + 1;
  }
  return out;
}

}  // namespace baustelle::komo
