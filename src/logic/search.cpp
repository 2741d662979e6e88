#include "logic/search.hpp"

#include <algorithm>
#include <cassert>
#include <climits>
#include <stdexcept>

namespace baustelle::logic {
namespace {

constexpr int kUnreachable = INT_MAX;

// Appends the applicable actions of s found through an anchor index.
void collectApplicable(const GroundTask& t, const std::uint64_t* s, const int* anchor_begin,
                       const int* anchor_actions, const std::uint64_t* mask, int num_words,
                       const std::vector<int>& unanchored, std::vector<int>& out) {
  for (int a : unanchored) {
    if (isApplicable(t, s, a)) out.push_back(a);
  }
  for (int w = 0; w < num_words; ++w) {
    for (std::uint64_t bits = s[w] & mask[w]; bits; bits &= bits - 1) {
      const int atom = w * 64 + std::countr_zero(bits);
      for (int i = anchor_begin[atom], e = anchor_begin[atom + 1]; i < e; ++i) {
        if (isApplicable(t, s, anchor_actions[i])) out.push_back(anchor_actions[i]);
      }
    }
  }
}

bool contains(std::span<const int> v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

bool clausesHold(const GroundTask& t, const std::uint64_t* s, int first, int end) {
  for (int c = first; c < end; ++c) {
    bool any = false;
    for (int lit : t.clause(c)) any = any || (testAtom(s, literalAtom(lit)) != literalNegated(lit));
    if (!any) return false;
  }
  return true;
}

// The skeleton search of one call; members alias the workspace.
class SkeletonSearch {
 public:
  SkeletonSearch(const GroundTask& t, const State& root, const SkeletonSearchOptions& o,
                 SkeletonSearchWorkspace& ws)
      : t_(t), root_(root), o_(o), ws_(ws) {}

  SkeletonSearchResult run();

 private:
  bool isGoalAtom(int atom) const { return t_.atom_predicate[atom] == ws_.goal_predicate; }
  void setUp();
  void computeSupportRanks();
  void buildIndex();
  bool achieverRequirementsWithin(int a, int m, const std::uint64_t* s) const;
  bool rankWithin(int g, int m, const std::uint64_t* s) const;
  void reconstruct(int node);

  const GroundTask& t_;
  const State& root_;
  const SkeletonSearchOptions& o_;
  SkeletonSearchWorkspace& ws_;
  int achieved_ = 0;  // new goal atoms in the state being expanded (for rankWithin)
};

void SkeletonSearch::setUp() {
  if (o_.n_h < 1 || o_.n_h > 255) throw std::invalid_argument("enumerateSkeletons: n_h in 1..255");
  if (root_.numAtoms() != t_.numAtoms()) {
    throw std::invalid_argument("enumerateSkeletons: root state is not a state of this task");
  }
  const int pred = t_.predicateId(o_.goal_predicate);
  if (pred < 0 || t_.predicate_arity[pred] != 1 || !t_.predicate_fluent[pred]) {
    throw std::invalid_argument("enumerateSkeletons: goal predicate '" + o_.goal_predicate +
                                "' must be a unary fluent predicate of the domain");
  }
  ws_.goal_predicate = pred;
  const int type = t_.predicate_param_types[pred][0];
  ws_.goal_atom_of_object.assign(t_.numObjects(), -1);
  for (int obj = 0; obj < t_.numObjects(); ++obj) {
    if (t_.objectIsA(obj, type)) ws_.goal_atom_of_object[obj] = t_.unaryAtom(pred, obj);
  }
  // Objects of the goal type without a goal atom can never be closed: mark them with -2 so they
  // count as focus objects that can never be placed.
  for (int obj = 0; obj < t_.numObjects(); ++obj) {
    if (t_.objectIsA(obj, type) && ws_.goal_atom_of_object[obj] < 0) {
      ws_.goal_atom_of_object[obj] = -2;
    }
  }
  ws_.goal_monotone =
      std::none_of(t_.del.begin(), t_.del.end(), [&](int x) { return isGoalAtom(x); });

  // Achievers of each goal atom (CSR over atoms).
  const int na = t_.numAtoms();
  ws_.achiever_begin.assign(na + 1, 0);
  for (int x : t_.add) {
    if (isGoalAtom(x)) ++ws_.achiever_begin[x + 1];
  }
  for (int i = 0; i < na; ++i) ws_.achiever_begin[i + 1] += ws_.achiever_begin[i];
  ws_.achievers.assign(ws_.achiever_begin[na], 0);
  std::vector<int> fill(ws_.achiever_begin.begin(), ws_.achiever_begin.end() - 1);
  for (int a = 0; a < t_.numActions(); ++a) {
    for (int x : t_.adds(a)) {
      if (isGoalAtom(x)) ws_.achievers[fill[x]++] = a;
    }
  }
}

// True when every goal atom action a requires (positive preconditions, and one literal of each
// clause made only of positive goal atoms) has support rank <= m in s. Other preconditions are
// ignored: a relaxation, so the rank is a lower bound.
bool SkeletonSearch::achieverRequirementsWithin(int a, int m, const std::uint64_t* s) const {
  for (int y : t_.prePos(a)) {
    if (isGoalAtom(y) && !rankWithin(y, m, s)) return false;
  }
  for (int c = t_.clauseFirst(a); c < t_.clauseEnd(a); ++c) {
    const auto lits = t_.clause(c);
    const bool goal_clause = std::all_of(lits.begin(), lits.end(), [&](int lit) {
      return !literalNegated(lit) && isGoalAtom(literalAtom(lit));
    });
    if (!goal_clause) continue;
    const bool any = std::any_of(lits.begin(), lits.end(),
                                 [&](int lit) { return rankWithin(literalAtom(lit), m, s); });
    if (!any) return false;
  }
  return true;
}

// Is the support rank of goal atom g in s at most m? Atoms true in s have rank 0.
bool SkeletonSearch::rankWithin(int g, int m, const std::uint64_t* s) const {
  if (g < 0) return false;
  if (testAtom(s, g)) return true;
  if (m <= 0) return false;
  if (ws_.goal_monotone) {
    // Achieving k goal atoms lowers a rank by at most k, and never raises it (no deletes).
    const int r = ws_.support_rank[g];
    if (r <= m) return true;
    if (r == kUnreachable || r - achieved_ > m) return false;
  }
  for (int i = ws_.achiever_begin[g]; i < ws_.achiever_begin[g + 1]; ++i) {
    if (achieverRequirementsWithin(ws_.achievers[i], m - 1, s)) return true;
  }
  return false;
}

void SkeletonSearch::computeSupportRanks() {
  const int na = t_.numAtoms();
  ws_.support_rank.assign(na, kUnreachable);
  for (int x = 0; x < na; ++x) {
    if (isGoalAtom(x) && root_.test(x)) ws_.support_rank[x] = 0;
  }
  // Value iteration, one level per round; level L uses only ranks < L.
  std::vector<int> newly;
  for (int level = 1; level <= o_.n_h; ++level) {
    newly.clear();
    for (int x = 0; x < na; ++x) {
      if (!isGoalAtom(x) || ws_.support_rank[x] != kUnreachable) continue;
      for (int i = ws_.achiever_begin[x]; i < ws_.achiever_begin[x + 1]; ++i) {
        const int a = ws_.achievers[i];
        bool ok = true;
        for (int y : t_.prePos(a)) ok = ok && (!isGoalAtom(y) || ws_.support_rank[y] < level);
        for (int c = t_.clauseFirst(a); c < t_.clauseEnd(a) && ok; ++c) {
          const auto lits = t_.clause(c);
          bool goal_clause = true;
          bool any = false;
          for (int lit : lits) {
            goal_clause = goal_clause && !literalNegated(lit) && isGoalAtom(literalAtom(lit));
            any = any || ws_.support_rank[literalAtom(lit)] < level;
          }
          ok = !goal_clause || any;
        }
        if (ok) {
          newly.push_back(x);
          break;
        }
      }
    }
    for (int x : newly) ws_.support_rank[x] = level;
  }
}

// Anchor index restricted to actions whose goal-type arguments can all be placed in time.
void SkeletonSearch::buildIndex() {
  const int na = t_.numAtoms();
  ws_.anchor_begin.assign(na + 1, 0);
  ws_.unanchored.clear();
  std::vector<char> allowed(t_.numActions(), 1);
  for (int a = 0; a < t_.numActions(); ++a) {
    for (int obj : t_.actionArgs(a)) {
      const int g = ws_.goal_atom_of_object[obj];
      if (g == -1) continue;  // not a goal-type object
      if (g < 0 || ws_.support_rank[g] > o_.n_h) allowed[a] = 0;
    }
    if (!allowed[a]) continue;
    const int anchor = t_.anchor_of_action[a];
    if (anchor < 0) {
      ws_.unanchored.push_back(a);
    } else {
      ++ws_.anchor_begin[anchor + 1];
    }
  }
  for (int i = 0; i < na; ++i) ws_.anchor_begin[i + 1] += ws_.anchor_begin[i];
  ws_.anchor_actions.assign(ws_.anchor_begin[na], 0);
  std::vector<int> fill(ws_.anchor_begin.begin(), ws_.anchor_begin.end() - 1);
  for (int a = 0; a < t_.numActions(); ++a) {
    if (allowed[a] && t_.anchor_of_action[a] >= 0) {
      ws_.anchor_actions[fill[t_.anchor_of_action[a]]++] = a;
    }
  }
  ws_.anchor_mask.assign(t_.numWords(), 0);
  for (int i = 0; i < na; ++i) {
    if (ws_.anchor_begin[i + 1] > ws_.anchor_begin[i]) ws_.anchor_mask[wordOf(i)] |= bitOf(i);
  }
}

// Fills ws_.path with the actions from the root to node and ws_.state with its state.
void SkeletonSearch::reconstruct(int node) {
  ws_.path.clear();
  for (int i = node; ws_.nodes[i].parent >= 0; i = ws_.nodes[i].parent) {
    ws_.path.push_back(ws_.nodes[i].action);
  }
  std::reverse(ws_.path.begin(), ws_.path.end());
  std::copy(root_.words().begin(), root_.words().end(), ws_.state.words().begin());
  for (int a : ws_.path) applyAction(t_, a, ws_.state.data());
}

SkeletonSearchResult SkeletonSearch::run() {
  setUp();
  if (o_.prune) {
    computeSupportRanks();
    buildIndex();
  }
  const int* anchor_begin = o_.prune ? ws_.anchor_begin.data() : t_.anchor_begin.data();
  const int* anchor_actions = o_.prune ? ws_.anchor_actions.data() : t_.anchor_actions.data();
  const std::uint64_t* mask = o_.prune ? ws_.anchor_mask.data() : t_.anchor_mask.data();
  const std::vector<int>& unanchored = o_.prune ? ws_.unanchored : t_.unanchored_actions;

  SkeletonSearchResult result;
  ws_.state = root_;
  ws_.nodes.clear();
  ws_.nodes.push_back({-1, -1, 0, 0, 0});
  const std::uint64_t* root = root_.data();
  const int n_h = o_.n_h;
  bool stopped = false;
  std::size_t next = 0;
  for (; next < ws_.nodes.size() && !stopped; ++next) {
    if (result.expansions >= o_.max_expansions || ws_.nodes.size() >= o_.max_nodes) {
      stopped = true;
      break;
    }
    const SkeletonSearchWorkspace::Node node = ws_.nodes[next];
    if (node.achieved >= n_h) continue;  // a skeleton or an overshoot: never extended
    if (o_.max_length > 0 && node.depth >= o_.max_length) continue;
    reconstruct(static_cast<int>(next));
    const std::uint64_t* s = ws_.state.data();
    achieved_ = node.achieved;

    ws_.open_objects.clear();
    for (int a : ws_.path) {
      for (int obj : t_.actionArgs(a)) {
        const int g = ws_.goal_atom_of_object[obj];
        if (g == -1 || (g >= 0 && testAtom(s, g)) || contains(ws_.open_objects, obj)) continue;
        ws_.open_objects.push_back(obj);
      }
    }
    assert(static_cast<int>(ws_.open_objects.size()) == node.open);

    ++result.expansions;
    ws_.applicable.clear();
    collectApplicable(t_, s, anchor_begin, anchor_actions, mask, t_.numWords(), unanchored,
                      ws_.applicable);
    const int remaining = n_h - node.achieved;
    for (int a : ws_.applicable) {
      const auto adds = t_.adds(a);
      const auto dels = t_.dels(a);
      // Goal atoms true after a: true before and not deleted, or added.
      auto holdsAfter = [&](int g) {
        return g >= 0 && ((testAtom(s, g) && !contains(dels, g)) || contains(adds, g));
      };
      int achieved = node.achieved;
      for (int x : adds) achieved += isGoalAtom(x) && !testAtom(s, x) && !testAtom(root, x);
      for (int x : dels) achieved -= isGoalAtom(x) && testAtom(s, x) && !testAtom(root, x);
      int open = 0;
      for (int obj : ws_.open_objects) open += !holdsAfter(ws_.goal_atom_of_object[obj]);
      ws_.new_focus.clear();
      for (int obj : t_.actionArgs(a)) {
        const int g = ws_.goal_atom_of_object[obj];
        if (g == -1 || contains(ws_.open_objects, obj) || contains(ws_.new_focus, obj)) continue;
        if (g >= 0 && testAtom(s, g)) continue;  // handling a placed part needs no placement
        ws_.new_focus.push_back(obj);
        open += !holdsAfter(g);
      }
      if (o_.max_open > 0 && open > o_.max_open) continue;
      if (o_.prune) {
        if (achieved + open > n_h) continue;
        bool ok = true;
        for (int obj : ws_.new_focus) {
          ok = ok && rankWithin(ws_.goal_atom_of_object[obj], remaining, s);
        }
        if (!ok) continue;
      }
      if (achieved < 0 || achieved > 255 || open > 255 || node.depth == UINT16_MAX) {
        throw std::length_error("enumerateSkeletons: node counters overflow");
      }
      ws_.nodes.push_back({static_cast<std::int32_t>(next), a,
                           static_cast<std::uint16_t>(node.depth + 1),
                           static_cast<std::uint8_t>(achieved), static_cast<std::uint8_t>(open)});
      ++result.generated;
      if (achieved == n_h && open == 0) {
        std::vector<int> sk = ws_.path;
        sk.push_back(a);
        result.skeletons.push_back(std::move(sk));
        if (o_.max_skeletons > 0 && result.skeletons.size() >= o_.max_skeletons) {
          stopped = true;
          break;
        }
      }
    }
  }
  result.exhausted = !stopped && next >= ws_.nodes.size();
  return result;
}

}  // namespace

State successor(const GroundTask& t, const State& s, int a) {
  State out = s;
  applyAction(t, a, out.data());
  return out;
}

void applicableActions(const GroundTask& t, const State& s, std::vector<int>& out) {
  collectApplicable(t, s.data(), t.anchor_begin.data(), t.anchor_actions.data(),
                    t.anchor_mask.data(), t.numWords(), t.unanchored_actions, out);
}

std::vector<int> applicableActions(const GroundTask& t, const State& s) {
  std::vector<int> out;
  applicableActions(t, s, out);
  return out;
}

bool isGoal(const GroundTask& t, const State& s) {
  if (t.goal_unsatisfiable) return false;
  for (int x : t.goal_pos) {
    if (!s.test(x)) return false;
  }
  for (int x : t.goal_neg) {
    if (s.test(x)) return false;
  }
  return clausesHold(t, s.data(), t.goal_clause_first, t.goal_clause_end);
}

SkeletonSearchResult enumerateSkeletons(const GroundTask& t, const State& root,
                                        const SkeletonSearchOptions& options,
                                        SkeletonSearchWorkspace& workspace) {
  return SkeletonSearch(t, root, options, workspace).run();
}

SkeletonSearchResult enumerateSkeletons(const GroundTask& t, const State& root,
                                        const SkeletonSearchOptions& options) {
  SkeletonSearchWorkspace ws;
  return enumerateSkeletons(t, root, options, ws);
}

std::vector<int> achievedObjects(const GroundTask& t, const std::vector<int>& skeleton,
                                 const std::string& goal_predicate) {
  const int pred = t.predicateId(goal_predicate);
  std::vector<int> out;
  if (pred < 0) return out;
  for (int a : skeleton) {
    for (int x : t.adds(a)) {
      if (t.atom_predicate[x] == pred && t.predicate_arity[pred] == 1) {
        out.push_back(t.atomArgs(x)[0]);
      }
    }
  }
  return out;
}

std::string skeletonText(const GroundTask& t, const std::vector<int>& skeleton) {
  std::string s;
  for (int a : skeleton) {
    if (!s.empty()) s += ' ';
    s += t.actionName(a);
  }
  return s;
}

}  // namespace baustelle::logic
