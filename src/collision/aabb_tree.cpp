#include "collision/aabb_tree.hpp"

#include <algorithm>
#include <cassert>

#include <fmt/format.h>

namespace baustelle {

namespace {
double surfaceArea(const Aabb& box) {
  const Vec3 s = box.size();
  return 2 * (s.x() * s.y() + s.y() * s.z() + s.z() * s.x());
}
Aabb merged(const Aabb& a, const Aabb& b) {
  Aabb m = a;
  m.extend(b);
  return m;
}
bool contains(const Aabb& outer, const Aabb& inner) {
  return (outer.lo.array() <= inner.lo.array()).all() &&
         (inner.hi.array() <= outer.hi.array()).all();
}
}  // namespace

int AabbTree::allocate() {
  if (free_ < 0) {
    nodes_.emplace_back();
    return static_cast<int>(nodes_.size()) - 1;
  }
  const int i = free_;
  free_ = nodes_[i].parent;
  nodes_[i] = Node{};
  return i;
}

void AabbTree::release(int i) {
  nodes_[i].parent = free_;
  nodes_[i].height = -1;
  free_ = i;
}

int AabbTree::insert(const Aabb& box, int value) {
  assert(!box.empty());
  const int leaf = allocate();
  nodes_[leaf].box = box;
  nodes_[leaf].value = value;
  nodes_[leaf].height = 0;
  insertLeaf(leaf);
  ++leaves_;
  return leaf;
}

void AabbTree::remove(int leaf) {
  assert(leaf >= 0 && leaf < static_cast<int>(nodes_.size()) && nodes_[leaf].isLeaf() &&
         nodes_[leaf].height == 0);
  removeLeaf(leaf);
  release(leaf);
  --leaves_;
}

void AabbTree::clear() {
  nodes_.clear();
  root_ = -1;
  free_ = -1;
  leaves_ = 0;
}

void AabbTree::refit(int i) {
  Node& n = nodes_[i];
  n.height = 1 + std::max(nodes_[n.child1].height, nodes_[n.child2].height);
  n.box = merged(nodes_[n.child1].box, nodes_[n.child2].box);
}

void AabbTree::insertLeaf(int leaf) {
  if (root_ < 0) {
    root_ = leaf;
    nodes_[leaf].parent = -1;
    return;
  }
  // Walk down choosing the child whose box grows least (surface area heuristic).
  const Aabb box = nodes_[leaf].box;
  int index = root_;
  while (!nodes_[index].isLeaf()) {
    const Node& n = nodes_[index];
    const double area = surfaceArea(n.box);
    const double combined = surfaceArea(merged(n.box, box));
    const double cost_here = 2 * combined;  // a new parent of this node and the leaf
    const double inherited = 2 * (combined - area);
    auto costOf = [&](int child) {
      const Node& c = nodes_[child];
      const double grown = surfaceArea(merged(c.box, box));
      return (c.isLeaf() ? grown : grown - surfaceArea(c.box)) + inherited;
    };
    const double cost1 = costOf(n.child1), cost2 = costOf(n.child2);
    if (cost_here < cost1 && cost_here < cost2) break;
    index = cost1 < cost2 ? n.child1 : n.child2;
  }
  const int sibling = index;
  const int old_parent = nodes_[sibling].parent;
  const int parent = allocate();  // may reallocate nodes_: no references held across it
  nodes_[parent].parent = old_parent;
  nodes_[parent].box = merged(box, nodes_[sibling].box);
  nodes_[parent].height = nodes_[sibling].height + 1;
  if (old_parent >= 0) {
    (nodes_[old_parent].child1 == sibling ? nodes_[old_parent].child1 : nodes_[old_parent].child2) =
        parent;
  } else {
    root_ = parent;
  }
  nodes_[parent].child1 = sibling;
  nodes_[parent].child2 = leaf;
  nodes_[sibling].parent = parent;
  nodes_[leaf].parent = parent;
  for (int i = nodes_[leaf].parent; i >= 0; i = nodes_[i].parent) {
    i = balance(i);
    refit(i);
  }
}

void AabbTree::removeLeaf(int leaf) {
  if (leaf == root_) {
    root_ = -1;
    return;
  }
  const int parent = nodes_[leaf].parent;
  const int grand = nodes_[parent].parent;
  const int sibling = nodes_[parent].child1 == leaf ? nodes_[parent].child2 : nodes_[parent].child1;
  if (grand >= 0) {
    (nodes_[grand].child1 == parent ? nodes_[grand].child1 : nodes_[grand].child2) = sibling;
    nodes_[sibling].parent = grand;
    release(parent);
    for (int i = grand; i >= 0; i = nodes_[i].parent) {
      i = balance(i);
      refit(i);
    }
  } else {
    root_ = sibling;
    nodes_[sibling].parent = -1;
    release(parent);
  }
}

// One AVL rotation at a if its subtrees' heights differ by more than one; returns the subtree's
// new root.
int AabbTree::balance(int ia) {
  Node& a = nodes_[ia];
  if (a.isLeaf() || a.height < 2) return ia;
  const int ib = a.child1, ic = a.child2;
  Node& b = nodes_[ib];
  Node& c = nodes_[ic];
  const int diff = c.height - b.height;
  auto replaceInParent = [&](int old_child, int new_child, int parent) {
    if (parent >= 0) {
      (nodes_[parent].child1 == old_child ? nodes_[parent].child1 : nodes_[parent].child2) =
          new_child;
    } else {
      root_ = new_child;
    }
  };
  if (diff > 1) {  // rotate c up
    const int i_f = c.child1, ig = c.child2;
    Node& f = nodes_[i_f];
    Node& g = nodes_[ig];
    c.child1 = ia;
    c.parent = a.parent;
    a.parent = ic;
    replaceInParent(ia, ic, c.parent);
    if (f.height > g.height) {
      c.child2 = i_f;
      a.child2 = ig;
      g.parent = ia;
    } else {
      c.child2 = ig;
      a.child2 = i_f;
      f.parent = ia;
    }
    refit(ia);
    refit(ic);
    return ic;
  }
  if (diff < -1) {  // rotate b up
    const int id = b.child1, ie = b.child2;
    Node& d = nodes_[id];
    Node& e = nodes_[ie];
    b.child1 = ia;
    b.parent = a.parent;
    a.parent = ib;
    replaceInParent(ia, ib, b.parent);
    if (d.height > e.height) {
      b.child2 = id;
      a.child1 = ie;
      e.parent = ia;
    } else {
      b.child2 = ie;
      a.child1 = id;
      d.parent = ia;
    }
    refit(ia);
    refit(ib);
    return ib;
  }
  return ia;
}

std::string AabbTree::validate() const {
  if (root_ < 0) return leaves_ == 0 ? "" : "empty root with leaves";
  if (nodes_[root_].parent != -1) return "root has a parent";
  int leaves = 0;
  std::vector<int> stack = {root_};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const Node& n = nodes_[i];
    if (n.isLeaf()) {
      ++leaves;
      if (n.height != 0) return fmt::format("leaf {} has height {}", i, n.height);
      continue;
    }
    for (int c : {n.child1, n.child2}) {
      if (nodes_[c].parent != i)
        return fmt::format("node {}: child {} has parent {}", i, c, nodes_[c].parent);
      if (!contains(n.box, nodes_[c].box))
        return fmt::format("node {} does not contain child {}", i, c);
      stack.push_back(c);
    }
    const int h1 = nodes_[n.child1].height, h2 = nodes_[n.child2].height;
    if (n.height != 1 + std::max(h1, h2)) return fmt::format("node {} has a stale height", i);
  }
  if (leaves != leaves_) return fmt::format("{} leaves reachable, {} inserted", leaves, leaves_);
  return "";
}

}  // namespace baustelle
