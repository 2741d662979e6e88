#pragma once
// A dynamic bounding-volume hierarchy of axis-aligned boxes: Box2D's b2DynamicTree (E. Catto)
// in 3-D, with surface-area-heuristic insertion and AVL rotations. Insertion and removal are
// O(log n), so a scene that gains a part per construction step never needs a rebuild.

#include <string>
#include <vector>

#include "geometry/convex.hpp"

namespace baustelle {

/// A balanced binary tree over boxes; each leaf carries an int value (the caller's handle).
class AabbTree {
 public:
  /// Inserts a leaf for box (world frame, metres) carrying value; returns the leaf handle.
  int insert(const Aabb& box, int value);
  /// Removes a leaf returned by insert.
  void remove(int leaf);
  /// Removes everything (keeps the storage).
  void clear();

  int value(int leaf) const { return nodes_[leaf].value; }
  const Aabb& box(int leaf) const { return nodes_[leaf].box; }
  int size() const { return leaves_; }
  /// Height of the tree: 0 for one leaf, -1 when empty.
  int height() const { return root_ < 0 ? -1 : nodes_[root_].height; }

  /// Calls visit(value) for every leaf whose box overlaps query grown by margin (metres).
  /// stack is the caller's scratch (reused across calls: no allocation once it has grown).
  template <class Visit>
  void query(const Aabb& query, double margin, std::vector<int>& stack, Visit&& visit) const {
    if (root_ < 0) return;
    stack.clear();
    stack.push_back(root_);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const Node& node = nodes_[i];
      if (!node.box.overlaps(query, margin)) continue;
      if (node.isLeaf()) {
        visit(node.value);
      } else {
        stack.push_back(node.child1);
        stack.push_back(node.child2);
      }
    }
  }

  /// Checks parent links, heights and that every box contains its children's;
  /// returns the first problem, or "" when the tree is sound. For tests.
  std::string validate() const;

 private:
  struct Node {
    Aabb box;
    int parent = -1;  // next free node when on the free list
    int child1 = -1;
    int child2 = -1;
    int height = 0;  // leaf 0; -1 when free
    int value = -1;
    bool isLeaf() const { return child1 < 0; }
  };

  int allocate();
  void release(int i);
  void insertLeaf(int leaf);
  void removeLeaf(int leaf);
  int balance(int a);
  void refit(int i);

  std::vector<Node> nodes_;
  int root_ = -1;
  int free_ = -1;
  int leaves_ = 0;
};

}  // namespace baustelle
