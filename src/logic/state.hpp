#pragma once
// A symbolic state: the set of true fluent ground atoms of a GroundTask, as a bitset (one bit per
// interned atom id, 64 atoms a word). Static facts are not stored; they are compiled into the
// ground actions.

#include <bit>
#include <cstdint>
#include <span>
#include <vector>

namespace baustelle::logic {

/// Word index and mask of atom id in a bitset.
inline constexpr int wordOf(int atom) { return atom >> 6; }
inline constexpr std::uint64_t bitOf(int atom) { return std::uint64_t{1} << (atom & 63); }
/// True when atom is set in the bitset words.
inline bool testAtom(const std::uint64_t* words, int atom) {
  return (words[wordOf(atom)] & bitOf(atom)) != 0;
}

/// Value type holding one state. Cheap to copy (a few hundred bytes for 376 parts).
class State {
 public:
  State() = default;
  /// All atoms false.
  explicit State(int num_atoms)
      : words_(static_cast<std::size_t>((num_atoms + 63) / 64), 0), num_atoms_(num_atoms) {}

  int numAtoms() const { return num_atoms_; }
  bool test(int atom) const { return testAtom(words_.data(), atom); }
  void set(int atom) { words_[wordOf(atom)] |= bitOf(atom); }
  void reset(int atom) { words_[wordOf(atom)] &= ~bitOf(atom); }
  void assign(int atom, bool value) { value ? set(atom) : reset(atom); }
  /// Number of true atoms.
  int count() const {
    int n = 0;
    for (std::uint64_t w : words_) n += std::popcount(w);
    return n;
  }
  /// Ids of the true atoms, ascending.
  std::vector<int> trueAtoms() const {
    std::vector<int> out;
    for (std::size_t w = 0; w < words_.size(); ++w) {
      for (std::uint64_t bits = words_[w]; bits; bits &= bits - 1) {
        out.push_back(static_cast<int>(w * 64) + std::countr_zero(bits));
      }
    }
    return out;
  }
  std::span<const std::uint64_t> words() const { return words_; }
  std::span<std::uint64_t> words() { return words_; }
  const std::uint64_t* data() const { return words_.data(); }
  std::uint64_t* data() { return words_.data(); }

  bool operator==(const State& o) const = default;
  /// FNV-1a over the words, for hash maps of states.
  std::size_t hash() const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint64_t w : words_) h = (h ^ w) * 1099511628211ull;
    return static_cast<std::size_t>(h);
  }

 private:
  std::vector<std::uint64_t> words_;
  int num_atoms_ = 0;
};

struct StateHash {
  std::size_t operator()(const State& s) const { return s.hash(); }
};

}  // namespace baustelle::logic
