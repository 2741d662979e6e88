#include "stability/equilibrium.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <coin/ClpSimplex.hpp>

namespace baustelle {

void validate(const EquilibriumOptions& o, int num_interfaces) {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("equilibrium option " + what);
  };
  if (!(o.mu >= 0) || !std::isfinite(o.mu)) bad(fmt::format("mu = {} must be >= 0", o.mu));
  if (o.friction_sides < 3) bad(fmt::format("friction_sides = {} must be >= 3", o.friction_sides));
  if (!(o.bolt_tension >= 0) || !std::isfinite(o.bolt_tension)) {
    bad(fmt::format("bolt_tension = {} N must be >= 0", o.bolt_tension));
  }
  if (!(o.ground_bolt_tension >= 0) || !std::isfinite(o.ground_bolt_tension)) {
    bad(fmt::format("ground_bolt_tension = {} N must be >= 0", o.ground_bolt_tension));
  }
  if (!o.interface_bolt_tension.empty()) {
    if (static_cast<int>(o.interface_bolt_tension.size()) != num_interfaces) {
      bad(fmt::format("interface_bolt_tension has {} entries, the design has {} interfaces",
                      o.interface_bolt_tension.size(), num_interfaces));
    }
    for (double t : o.interface_bolt_tension) {
      if (!(t >= 0) || !std::isfinite(t)) bad(fmt::format("interface bolt tension {} < 0", t));
    }
  }
  if (!(o.lateral_fraction >= 0) || !std::isfinite(o.lateral_fraction)) {
    bad(fmt::format("lateral_fraction = {} must be >= 0", o.lateral_fraction));
  }
  if (o.lateral_fraction > 0) {
    const Vec3& d = o.lateral_direction;
    if (!d.allFinite() || d.head<2>().norm() < 1e-12 ||
        std::abs(d.z()) > 1e-9 * d.head<2>().norm()) {
      bad("lateral_direction must be a non-zero horizontal vector");
    }
  }
  if (!(o.tolerance > 0)) bad(fmt::format("tolerance = {} must be > 0", o.tolerance));
}

namespace {
constexpr double kDropTolerance = 1e-9;  // |matrix entry| below this is dropped (units of 1)

// A ClpSimplex with value semantics (deep copy), so a solver state can be checkpointed.
struct ClpHandle {
  std::unique_ptr<ClpSimplex> p;
  ClpHandle() = default;
  ClpHandle(const ClpHandle& o) : p(o.p ? std::make_unique<ClpSimplex>(*o.p) : nullptr) {}
  ClpHandle& operator=(const ClpHandle& o) {
    p = o.p ? std::make_unique<ClpSimplex>(*o.p) : nullptr;
    return *this;
  }
  ClpSimplex* operator->() const { return p.get(); }
  explicit operator bool() const { return p != nullptr; }
  void reset() { p.reset(); }
};
}  // namespace

// ------------------------------------------------------------------------------------------------
// The LP mirror: meaning, bounds and cost of every row and column, and the state it encodes.
// Matrix entries are not stored: they follow from a column's meaning and the rows of its bodies.
// ------------------------------------------------------------------------------------------------
struct EquilibriumSolver::Impl {
  const StabilityModel& model;
  const EquilibriumOptions& opt;
  int sides = 4;
  std::vector<double> gen_cos, gen_sin;
  std::vector<double> capacity;  ///< N by interface
  Vec3 lateral = Vec3::Zero();   ///< unit horizontal direction times lateral_fraction
  double prop_weight = 1;
  double f0 = 1, l0 = 1;

  std::vector<char> present, fixed;
  std::vector<int> state;  ///< present parts, in order of arrival
  std::vector<int> part_row, part_prop;
  std::vector<int> iface_begin, iface_end, iface_cap_row;
  std::map<int, PointSupport> supports;  ///< by id: every support with a column
  std::map<int, int> support_column;     ///< by id
  LinearProgram lp;
  ClpHandle clp;
  bool solved_once = false;
  bool has_basis = false;  ///< false after an interior-point solve (no vertex basis yet)

  Impl(const StabilityModel& m, const EquilibriumOptions& o) : model(m), opt(o) {
    validate(opt, static_cast<int>(model.interfaces.size()));
    const bool friction =
        opt.mu > 0 || std::any_of(model.interfaces.begin(), model.interfaces.end(),
                                  [](const ContactInterface& c) { return c.mu > 0; });
    sides = friction ? opt.friction_sides : 1;
    for (int p = 0; p < sides; ++p) {
      const double a = 2.0 * std::numbers::pi * p / sides;
      gen_cos.push_back(std::cos(a));
      gen_sin.push_back(std::sin(a));
    }
    capacity.resize(model.interfaces.size());
    for (size_t k = 0; k < capacity.size(); ++k) {
      const ContactInterface& c = model.interfaces[k];
      capacity[k] = !opt.interface_bolt_tension.empty() ? opt.interface_bolt_tension[k]
                    : c.tension >= 0                    ? c.tension
                    : c.body0 == Interface::kGround     ? opt.ground_bolt_tension
                                                        : opt.bolt_tension;
    }
    if (opt.lateral_fraction > 0) {
      lateral = opt.lateral_fraction * opt.lateral_direction.normalized();
    }
    prop_weight = opt.measure == ImbalanceMeasure::kExcessTension ? kPropPenalty : 1.0;
    f0 = model.force_scale;
    l0 = model.length_scale;
    clear();
  }

  void clear() {
    const int n = model.size();
    const int m = static_cast<int>(model.interfaces.size());
    present.assign(n, 0);
    fixed.assign(n, 0);
    state.clear();
    part_row.assign(n, -1);
    part_prop.assign(n, -1);
    iface_begin.assign(m, -1);
    iface_end.assign(m, -1);
    iface_cap_row.assign(m, -1);
    supports.clear();
    support_column.clear();
    lp = LinearProgram{};
    lp.force_scale = f0;
    lp.length_scale = l0;
    clp.reset();
    solved_once = false;
  }

  bool isFree(int b) const { return b >= 0 && present[b] && !fixed[b]; }
  bool isPresent(int b) const { return b == Interface::kGround || present[b]; }
  bool shouldBeActive(int k) const {
    const ContactInterface& c = model.interfaces[k];
    return isPresent(c.body0) && isPresent(c.body1) && (isFree(c.body0) || isFree(c.body1));
  }
  bool hasTension(int k) const {
    return opt.measure == ImbalanceMeasure::kExcessTension || capacity[k] > 0;
  }

  // Force on body1 of a compression or tension column, in F0 units.
  Vec3 columnForce(const LpColumn& col) const {
    const ContactInterface& c = model.interfaces[col.index];
    if (col.kind == LpColumn::Kind::kTension) return -c.normal_W;
    const double mu = c.mu >= 0 ? c.mu : opt.mu;  // the design's connection, else the options'
    return c.normal_W + mu * (gen_cos[col.sub] * c.t1_W + gen_sin[col.sub] * c.t2_W);
  }

  void addRow(LpRow row, double lo, double hi) {
    lp.rows.push_back(row);
    lp.row_lower.push_back(lo);
    lp.row_upper.push_back(hi);
  }
  void addColumn(LpColumn col, double cost) {
    lp.columns.push_back(col);
    lp.col_lower.push_back(0.0);
    lp.col_upper.push_back(COIN_DBL_MAX);
    lp.cost.push_back(cost);
  }

  void addPartRows(int i) {
    const StabilityPart& p = model.parts[i];
    part_row[i] = lp.numRows();
    // Rows read sum(contact forces) + props = -(gravity + lateral load).
    const Vec3 rhs = (Vec3(0, 0, p.weight) - p.weight * lateral) / f0;
    for (int a = 0; a < 3; ++a) addRow({LpRow::Kind::kForce, i, a}, rhs[a], rhs[a]);
    for (int a = 0; a < 3; ++a) addRow({LpRow::Kind::kMoment, i, a}, 0.0, 0.0);
    lp.load_weight += p.weight;
  }
  void addInterfaceColumns(int k) {
    const int nv = static_cast<int>(model.interfaces[k].vertices_W.size());
    iface_begin[k] = lp.numCols();
    for (int v = 0; v < nv; ++v) {
      for (int g = 0; g < sides; ++g) addColumn({LpColumn::Kind::kCompression, k, v, g}, 0.0);
    }
    if (hasTension(k)) {
      for (int v = 0; v < nv; ++v) addColumn({LpColumn::Kind::kTension, k, v, 0}, 0.0);
      if (opt.measure == ImbalanceMeasure::kExcessTension) {
        addColumn({LpColumn::Kind::kExcessTension, k, 0, 0}, 1.0);
      }
    }
    iface_end[k] = lp.numCols();
  }
  void addCapacityRow(int k) {
    if (!hasTension(k)) return;
    iface_cap_row[k] = lp.numRows();
    addRow({LpRow::Kind::kCapacity, k, 0}, -COIN_DBL_MAX, capacity[k] / f0);
  }
  void addProps(int i) {
    part_prop[i] = lp.numCols();
    const double moment_cost = prop_weight * l0 / model.parts[i].length;
    for (int a = 0; a < 3; ++a) {
      for (int s = 0; s < 2; ++s) addColumn({LpColumn::Kind::kPropForce, i, a, s}, prop_weight);
    }
    for (int a = 0; a < 3; ++a) {
      for (int s = 0; s < 2; ++s) addColumn({LpColumn::Kind::kPropMoment, i, a, s}, moment_cost);
    }
  }

  void addSupportColumn(const PointSupport& s, bool active) {
    supports[s.id] = s;
    support_column[s.id] = lp.numCols();
    addColumn({LpColumn::Kind::kSupport, s.part, s.id, 0}, 0.0);
    lp.col_upper.back() = active ? s.capacity / f0 : 0.0;
  }

  // Appends the (row, value) entries of column c in the rows that exist now, sorted by row
  // (CLP silently misbehaves on unsorted column entries: suboptimal "optimal" answers).
  void columnEntries(int c, std::vector<int>& rows, std::vector<double>& vals) const {
    const size_t begin = rows.size();
    appendColumnEntries(c, rows, vals);
    // Rounding leaves entries like cos(pi/2) = 6e-17; explicit near-zeros derail CLP too.
    size_t end = begin;
    for (size_t i = begin; i < rows.size(); ++i) {
      if (std::abs(vals[i]) > kDropTolerance) {
        rows[end] = rows[i];
        vals[end] = vals[i];
        ++end;
      }
    }
    rows.resize(end);
    vals.resize(end);
    for (size_t i = begin + 1; i < rows.size(); ++i) {
      for (size_t j = i; j > begin && rows[j - 1] > rows[j]; --j) {
        std::swap(rows[j - 1], rows[j]);
        std::swap(vals[j - 1], vals[j]);
      }
    }
  }

  void appendColumnEntries(int c, std::vector<int>& rows, std::vector<double>& vals) const {
    const LpColumn& col = lp.columns[c];
    switch (col.kind) {
      case LpColumn::Kind::kCompression:
      case LpColumn::Kind::kTension: {
        const ContactInterface& ci = model.interfaces[col.index];
        const Vec3 f = columnForce(col);
        const Vec3& v = ci.vertices_W[col.vertex];
        for (int side = 0; side < 2; ++side) {
          const int body = side == 0 ? ci.body1 : ci.body0;
          if (!isFree(body) || part_row[body] < 0) continue;
          const double s = side == 0 ? 1.0 : -1.0;
          const Vec3 m = ((v - model.parts[body].com_W) / l0).cross(f);
          for (int a = 0; a < 3; ++a) {
            rows.push_back(part_row[body] + a);
            vals.push_back(s * f[a]);
          }
          for (int a = 0; a < 3; ++a) {
            rows.push_back(part_row[body] + 3 + a);
            vals.push_back(s * m[a]);
          }
        }
        if (col.kind == LpColumn::Kind::kTension && iface_cap_row[col.index] >= 0) {
          rows.push_back(iface_cap_row[col.index]);
          vals.push_back(1.0);
        }
        break;
      }
      case LpColumn::Kind::kExcessTension:
        if (iface_cap_row[col.index] >= 0) {
          rows.push_back(iface_cap_row[col.index]);
          vals.push_back(-1.0);
        }
        break;
      case LpColumn::Kind::kPropForce:
      case LpColumn::Kind::kPropMoment:
        rows.push_back(part_row[col.index] + col.vertex +
                       (col.kind == LpColumn::Kind::kPropMoment ? 3 : 0));
        vals.push_back(col.sub == 0 ? 1.0 : -1.0);
        break;
      case LpColumn::Kind::kSupport: {
        // An upward unit force at the prop's head: (0, 0, 1) and ((q - com) / L0) x e_z.
        const int r = part_row[col.index];
        const Vec3 d = (supports.at(col.vertex).point_W - model.parts[col.index].com_W) / l0;
        rows.insert(rows.end(), {r + 2, r + 3, r + 4});
        vals.insert(vals.end(), {1.0, d.y(), -d.x()});
        break;
      }
    }
  }

  void checkState(std::span<const int> parts, std::span<const int> fixed_parts,
                  std::vector<char>& in, std::vector<char>& fx) const {
    const int n = model.size();
    in.assign(n, 0);
    fx.assign(n, 0);
    for (int p : parts) {
      if (p < 0 || p >= n) {
        throw std::invalid_argument(
            fmt::format("state part index {} out of range (design has {} parts)", p, n));
      }
      if (in[p]) throw std::invalid_argument(fmt::format("state part index {} repeated", p));
      in[p] = 1;
    }
    for (int p : fixed_parts) {
      if (p < 0 || p >= n || !in[p]) {
        throw std::invalid_argument(
            fmt::format("fixed part index {} is not one of the state's parts", p));
      }
      fx[p] = 1;
    }
  }

  static void checkSupports(std::span<const PointSupport> requested, int n) {
    std::vector<int> ids;
    for (const PointSupport& s : requested) {
      if (s.part < 0 || s.part >= n)
        throw std::invalid_argument(
            fmt::format("support {} under part index {} out of range", s.id, s.part));
      if (!(s.capacity >= 0) || !std::isfinite(s.capacity) || !s.point_W.allFinite())
        throw std::invalid_argument(
            fmt::format("support {}: capacity must be finite and >= 0, its point finite", s.id));
      ids.push_back(s.id);
    }
    std::sort(ids.begin(), ids.end());
    if (std::adjacent_find(ids.begin(), ids.end()) != ids.end())
      throw std::invalid_argument("support ids repeated");
  }

  // Builds the LP of the state from scratch (LP mirror only).
  void buildCold(std::span<const int> parts, const std::vector<char>& in,
                 const std::vector<char>& fx, std::span<const PointSupport> requested) {
    clear();
    present = in;
    fixed = fx;
    state.assign(parts.begin(), parts.end());
    for (int i : state) {
      if (!fixed[i]) addPartRows(i);
    }
    for (int k = 0; k < static_cast<int>(model.interfaces.size()); ++k) {
      if (shouldBeActive(k)) {
        addInterfaceColumns(k);
        addCapacityRow(k);
      }
    }
    for (int i : state) {
      if (!fixed[i]) addProps(i);
    }
    for (const PointSupport& s : requested) {
      if (isFree(s.part)) addSupportColumn(s, true);
    }
    lp.start.assign(1, 0);
    lp.index.clear();
    lp.value.clear();
    for (int c = 0; c < lp.numCols(); ++c) {
      columnEntries(c, lp.index, lp.value);
      lp.start.push_back(static_cast<int>(lp.index.size()));
    }
  }

  void loadIntoClp() {
    clp.p = std::make_unique<ClpSimplex>();
    clp->setLogLevel(0);
    clp->loadProblem(lp.numCols(), lp.numRows(), lp.start.data(), lp.index.data(), lp.value.data(),
                     lp.col_lower.data(), lp.col_upper.data(), lp.cost.data(), lp.row_lower.data(),
                     lp.row_upper.data());
    clp->createStatus();  // all-slack basis; warm starts edit it
  }

  // Whether the new state only adds parts and releases fixed ones.
  bool canExtend(const std::vector<char>& in, const std::vector<char>& fx) const {
    if (!clp || !solved_once || !has_basis) return false;  // an interior point has no basis
    for (int i : state) {
      if (!in[i]) return false;
      if (!fixed[i] && fx[i]) return false;
    }
    return true;
  }

  // Appends the rows and columns of the new state to the mirror and to CLP, with a primal
  // feasible basis: the new free parts hold their loads with basic props.
  // Returns whether it added anything.
  bool extend(std::span<const int> parts, const std::vector<char>& fx) {
    const std::vector<double> x_old(clp->primalColumnSolution(),
                                    clp->primalColumnSolution() + lp.numCols());
    std::vector<int> newly_present, newly_free;
    for (int p : parts) {
      if (!present[p]) {
        newly_present.push_back(p);
        if (!fx[p]) newly_free.push_back(p);
      } else if (fixed[p] && !fx[p]) {
        newly_free.push_back(p);
      }
    }
    if (newly_present.empty() && newly_free.empty()) return false;
    for (int p : newly_present) {
      present[p] = 1;
      state.push_back(p);
    }
    for (int p : parts) fixed[p] = fx[p];

    // 1. Equilibrium rows of the newly free parts, with their entries in existing columns
    //    (interfaces to free neighbours of a part that was held until now).
    const int old_rows = lp.numRows();
    const int old_cols = lp.numCols();
    for (int p : newly_free) addPartRows(p);
    std::vector<double> activity(lp.numRows() - old_rows, 0.0);
    {
      std::vector<std::vector<std::pair<int, double>>> row_entries(lp.numRows() - old_rows);
      std::vector<int> rows;
      std::vector<double> vals;
      for (int p : newly_free) {
        for (int k : model.parts[p].interfaces) {
          if (iface_begin[k] < 0) continue;
          for (int c = iface_begin[k]; c < iface_end[k]; ++c) {
            rows.clear();
            vals.clear();
            columnEntries(c, rows, vals);
            for (size_t e = 0; e < rows.size(); ++e) {
              if (rows[e] >= part_row[p] && rows[e] < part_row[p] + 6) {
                row_entries[rows[e] - old_rows].emplace_back(c, vals[e]);
                activity[rows[e] - old_rows] += vals[e] * x_old[c];
              }
            }
          }
        }
      }
      std::vector<CoinBigIndex> starts{0};
      std::vector<int> cols;
      std::vector<double> elems;
      for (auto& re : row_entries) {
        std::sort(re.begin(), re.end());
        for (const auto& [c, v] : re) {
          cols.push_back(c);
          elems.push_back(v);
        }
        starts.push_back(static_cast<CoinBigIndex>(cols.size()));
      }
      if (!row_entries.empty()) {
        clp->addRows(static_cast<int>(row_entries.size()), lp.row_lower.data() + old_rows,
                     lp.row_upper.data() + old_rows, starts.data(), cols.data(), elems.data());
      }
    }

    // 2. Columns of the interfaces that became active, and props of the newly free parts.
    std::vector<int> new_interfaces;
    const auto consider = [&](int p) {
      for (int k : model.parts[p].interfaces) {
        if (iface_begin[k] < 0 && shouldBeActive(k)) {
          iface_begin[k] = 0;  // claimed; set for real below
          new_interfaces.push_back(k);
        }
      }
    };
    for (int p : newly_present) consider(p);
    for (int p : newly_free) consider(p);
    std::sort(new_interfaces.begin(), new_interfaces.end());
    for (int k : new_interfaces) addInterfaceColumns(k);
    for (int p : newly_free) addProps(p);
    {
      std::vector<CoinBigIndex> starts{0};
      std::vector<int> rows;
      std::vector<double> vals;
      for (int c = old_cols; c < lp.numCols(); ++c) {
        columnEntries(c, rows, vals);  // capacity rows of new interfaces do not exist yet
        starts.push_back(static_cast<CoinBigIndex>(rows.size()));
      }
      if (lp.numCols() > old_cols) {
        clp->addColumns(lp.numCols() - old_cols, lp.col_lower.data() + old_cols,
                        lp.col_upper.data() + old_cols, lp.cost.data() + old_cols, starts.data(),
                        rows.data(), vals.data());
      }
    }

    // 3. Capacity rows of the new interfaces.
    const int cap_rows_begin = lp.numRows();
    for (int k : new_interfaces) addCapacityRow(k);
    if (lp.numRows() > cap_rows_begin) {
      std::vector<CoinBigIndex> starts{0};
      std::vector<int> cols;
      std::vector<double> elems;
      for (int r = cap_rows_begin; r < lp.numRows(); ++r) {
        const int k = lp.rows[r].index;
        for (int c = iface_begin[k]; c < iface_end[k]; ++c) {
          const LpColumn::Kind kind = lp.columns[c].kind;
          if (kind == LpColumn::Kind::kTension || kind == LpColumn::Kind::kExcessTension) {
            cols.push_back(c);
            elems.push_back(kind == LpColumn::Kind::kTension ? 1.0 : -1.0);
          }
        }
        starts.push_back(static_cast<CoinBigIndex>(cols.size()));
      }
      clp->addRows(lp.numRows() - cap_rows_begin, lp.row_lower.data() + cap_rows_begin,
                   lp.row_upper.data() + cap_rows_begin, starts.data(), cols.data(), elems.data());
    }

    // 4. Basis: new equilibrium rows nonbasic at their (equality) bound, each held by one basic
    //    prop; new contact columns at zero; capacity rows basic (slack, 0 <= capacity).
    for (int c = old_cols; c < lp.numCols(); ++c) {
      clp->setColumnStatus(c, ClpSimplex::atLowerBound);
      clp->primalColumnSolution()[c] = 0.0;
    }
    for (int r = cap_rows_begin; r < lp.numRows(); ++r) clp->setRowStatus(r, ClpSimplex::basic);
    for (int p : newly_free) {
      for (int a = 0; a < 6; ++a) {
        const int r = part_row[p] + a;
        clp->setRowStatus(r, ClpSimplex::atLowerBound);
        const double needed = lp.row_lower[r] - activity[r - old_rows];
        const int plus = part_prop[p] + 2 * a;  // force props then moment props, + then -
        const int col = needed >= 0 ? plus : plus + 1;
        clp->setColumnStatus(col, ClpSimplex::basic);
        clp->primalColumnSolution()[col] = std::abs(needed);
      }
    }
    return true;
  }

  // Gives the state exactly the requested supports under free parts: new ones get a column at
  // zero (nonbasic: the basis stays primal feasible), the others' upper bounds become their
  // capacity or 0. A bound cut under a basic column's value leaves the basis primal infeasible;
  // the simplex that follows (run()) repairs it.
  // Returns the support columns whose bounds it cut when that is all it changed (no support
  // added or given back: the basis then stays dual feasible), nullopt otherwise.
  std::optional<std::vector<int>> applySupports(std::span<const PointSupport> requested) {
    std::map<int, const PointSupport*> wanted;
    for (const PointSupport& s : requested) {
      if (isFree(s.part)) wanted[s.id] = &s;
    }
    const int old_cols = lp.numCols();
    for (const auto& [id, s] : wanted) {
      const auto it = supports.find(id);
      if (it != supports.end() && (it->second.part != s->part || it->second.point_W != s->point_W))
        throw std::invalid_argument(
            fmt::format("support {} moved: a support id names one prop for the solver's life", id));
      if (it == supports.end()) addSupportColumn(*s, true);
    }
    if (lp.numCols() > old_cols) {
      std::vector<CoinBigIndex> starts{0};
      std::vector<int> rows;
      std::vector<double> vals;
      for (int c = old_cols; c < lp.numCols(); ++c) {
        columnEntries(c, rows, vals);
        starts.push_back(static_cast<CoinBigIndex>(rows.size()));
      }
      clp->addColumns(lp.numCols() - old_cols, lp.col_lower.data() + old_cols,
                      lp.col_upper.data() + old_cols, lp.cost.data() + old_cols, starts.data(),
                      rows.data(), vals.data());
      for (int c = old_cols; c < lp.numCols(); ++c) {
        clp->setColumnStatus(c, ClpSimplex::atLowerBound);
        clp->primalColumnSolution()[c] = 0.0;
      }
    }
    std::vector<int> cut;
    bool released = lp.numCols() > old_cols;
    for (const auto& [id, c] : support_column) {
      const auto w = wanted.find(id);
      const double upper = w == wanted.end() ? 0.0 : w->second->capacity / f0;
      if (lp.col_upper[c] != upper) {
        if (upper < lp.col_upper[c])
          cut.push_back(c);
        else
          released = true;
        lp.col_upper[c] = upper;
        clp->setColumnUpper(c, upper);
      }
    }
    if (cut.empty() || released) return std::nullopt;
    return cut;
  }

  EquilibriumResult extract(bool warm) const {
    EquilibriumResult res;
    res.solved = lp.numRows() == 0 || clp->isProvenOptimal();
    res.warm_started = warm;
    res.rows = lp.numRows();
    res.columns = lp.numCols();
    res.iterations = clp->numberIterations();
    const double* x = clp->primalColumnSolution();
    double total_cost = 0;
    for (int c = 0; c < lp.numCols(); ++c) total_cost += lp.cost[c] * std::max(0.0, x[c]);
    for (const auto& [id, c] : support_column) {
      if (x[c] * f0 > 1e-9) res.support_forces.emplace_back(id, x[c] * f0);
    }
    for (int i : state) res.free_parts += fixed[i] ? 0 : 1;
    const double load = lp.load_weight > 0 ? lp.load_weight : 1.0;
    res.objective = total_cost * f0 / load;
    res.stands = res.solved && (res.free_parts == 0 || res.objective <= opt.tolerance);

    std::vector<PartImbalance> imb(model.size());
    for (int k = 0; k < static_cast<int>(model.interfaces.size()); ++k) {
      if (iface_begin[k] < 0) continue;
      InterfaceLoad load_k;
      load_k.interface = k;
      for (int c = iface_begin[k]; c < iface_end[k]; ++c) {
        const LpColumn& col = lp.columns[c];
        const double v = std::max(0.0, x[c]) * f0;
        if (col.kind == LpColumn::Kind::kExcessTension) {
          load_k.excess_tension += v;
          continue;
        }
        load_k.force_W += v * columnForce(col);
        if (col.kind == LpColumn::Kind::kTension) load_k.tension += v;
      }
      load_k.normal = load_k.force_W.dot(model.interfaces[k].normal_W);
      if (load_k.excess_tension > 0) {
        const ContactInterface& ci = model.interfaces[k];
        const int owner = isFree(ci.body1) ? ci.body1 : ci.body0;
        imb[owner].excess_tension += load_k.excess_tension;
      }
      res.loads.push_back(load_k);
    }
    for (int i : state) {
      if (fixed[i]) continue;
      PartImbalance& pi = imb[i];
      pi.part = i;
      const StabilityPart& sp = model.parts[i];
      double l1 = pi.excess_tension;
      for (int a = 0; a < 3; ++a) {
        const double fp = x[part_prop[i] + 2 * a], fm = x[part_prop[i] + 2 * a + 1];
        const double mp = x[part_prop[i] + 6 + 2 * a], mm = x[part_prop[i] + 7 + 2 * a];
        pi.prop_force_W[a] = (fp - fm) * f0;
        pi.prop_moment_W[a] = (mp - mm) * f0 * l0;
        l1 += (std::max(0.0, fp) + std::max(0.0, fm)) * f0 +
              (std::max(0.0, mp) + std::max(0.0, mm)) * f0 * l0 / sp.length;
      }
      pi.fraction = sp.weight > 0 ? l1 / sp.weight : (l1 > 0 ? INFINITY : 0.0);
      if (!res.stands && pi.fraction > opt.tolerance) res.unbalanced.push_back(pi);
    }
    std::sort(res.unbalanced.begin(), res.unbalanced.end(),
              [](const PartImbalance& a, const PartImbalance& b) {
                return a.fraction != b.fraction ? a.fraction > b.fraction : a.part < b.part;
              });
    return res;
  }
};

EquilibriumSolver::EquilibriumSolver(const StabilityModel& model, EquilibriumOptions options)
    : model_(model),
      options_(std::move(options)),
      impl_(std::make_unique<Impl>(model_, options_)) {}

EquilibriumSolver::~EquilibriumSolver() = default;

void EquilibriumSolver::reset() { impl_->clear(); }

void EquilibriumSolver::saveCheckpoint() {
  checkpoint_ = impl_->solved_once ? std::make_unique<Impl>(*impl_) : nullptr;
}

bool EquilibriumSolver::restoreCheckpoint() {
  if (!checkpoint_) return false;
  impl_ = std::make_unique<Impl>(*checkpoint_);
  return true;
}

std::vector<int> EquilibriumSolver::checkpointParts() const {
  if (!checkpoint_) return {};
  std::vector<int> parts = checkpoint_->state;
  std::sort(parts.begin(), parts.end());
  return parts;
}

EquilibriumResult EquilibriumSolver::solve(std::span<const int> parts, std::span<const int> fixed,
                                           std::span<const PointSupport> supports) {
  return *run(parts, fixed, supports, false);
}

std::optional<EquilibriumResult> EquilibriumSolver::standing(
    std::span<const int> parts, std::span<const int> fixed,
    std::span<const PointSupport> supports) {
  std::optional<EquilibriumResult> r = run(parts, fixed, supports, true);
  if (r && !r->stands) r.reset();
  return r;
}

std::optional<EquilibriumResult> EquilibriumSolver::run(std::span<const int> parts,
                                                        std::span<const int> fixed,
                                                        std::span<const PointSupport> supports,
                                                        bool verdict_only) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& im = *impl_;
  std::vector<char> in, fx;
  im.checkState(parts, fixed, in, fx);
  Impl::checkSupports(supports, model_.size());
  const bool warm = options_.warm_start && im.canExtend(in, fx);
  if (warm) {
    const bool grew = im.extend(parts, fx);
    // Props taken away from a solved state: the optimal basis stays dual feasible and the dual
    // simplex repairs it. For a verdict (a removal try, which mostly fails) that took as long
    // as a cut bound under the primal simplex (thousands of pivots, 0.5 s at 80 parts);
    // pricing the prop's force instead and staying primal feasible is about twice as fast.
    const std::optional<std::vector<int>> cut = im.applySupports(supports);
    const bool only_cut = cut && !grew;
    if (only_cut && verdict_only) {
      // Stands without them iff they can be unloaded: their bounds given back, each unit of
      // their force priced as a prop's, the primal simplex goes on from a feasible basis.
      for (const int c : *cut) {
        im.clp->setColumnUpper(c, im.supports.at(im.lp.columns[c].vertex).capacity / im.f0);
        im.clp->setObjectiveCoefficient(c, im.prop_weight);
      }
      im.clp->primal();
      const double load = im.lp.load_weight > 0 ? im.lp.load_weight : 1.0;
      const bool stands = im.clp->isProvenOptimal() &&
                          im.clp->objectiveValue() * im.f0 / load <= options_.tolerance;
      for (const int c : *cut) {
        im.clp->setObjectiveCoefficient(c, 0.0);
        im.clp->setColumnUpper(c, 0.0);
      }
      im.solved_once = stands;  // else no basis for the state without them
      if (!stands) return std::nullopt;
      im.clp->primal();
    } else if (only_cut) {
      im.clp->dual();
    } else {
      im.clp->primal();
    }
  } else {
    im.buildCold(parts, in, fx, supports);
    im.loadIntoClp();
    im.has_basis = im.lp.numRows() < options_.barrier_min_rows;
    if (im.lp.numRows() == 0) {
      // Nothing free: nothing to solve (CLP is not asked about an empty LP).
    } else if (im.has_basis) {
      im.clp->dual();
    } else {
      im.clp->barrier(false);
    }
  }
  if (im.lp.numRows() > 0 && !im.clp->isProvenOptimal()) {  // numerical trouble: retry
    im.clp->allSlackBasis(true);
    im.clp->dual();
    im.has_basis = true;
  }
  im.solved_once = im.lp.numRows() == 0 || im.clp->isProvenOptimal();
  EquilibriumResult res = im.extract(warm);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

LinearProgram equilibriumLp(const StabilityModel& model, std::span<const int> parts,
                            std::span<const int> fixed, const EquilibriumOptions& options,
                            std::span<const PointSupport> supports) {
  EquilibriumSolver::Impl im(model, options);
  std::vector<char> in, fx;
  im.checkState(parts, fixed, in, fx);
  EquilibriumSolver::Impl::checkSupports(supports, model.size());
  im.buildCold(parts, in, fx, supports);
  return std::move(im.lp);
}

EquilibriumResult checkEquilibrium(const StabilityModel& model, std::span<const int> parts,
                                   std::span<const int> fixed, const EquilibriumOptions& options,
                                   std::span<const PointSupport> supports) {
  EquilibriumOptions cold = options;
  cold.warm_start = false;
  EquilibriumSolver solver(model, cold);
  return solver.solve(parts, fixed, supports);
}

double psiEquilibrium(EquilibriumSolver& solver, std::span<const int> placed,
                      std::span<const int> new_parts) {
  std::vector<int> state(placed.begin(), placed.end());
  std::vector<int> sorted = state;
  std::sort(sorted.begin(), sorted.end());
  if (!state.empty()) {
    const std::vector<int> saved = solver.checkpointParts();
    if (saved == sorted) {
      solver.restoreCheckpoint();
    } else {
      // An older checkpoint inside U (the previous subgoal's U) still warm-starts U.
      if (!saved.empty() &&
          std::includes(sorted.begin(), sorted.end(), saved.begin(), saved.end())) {
        solver.restoreCheckpoint();
      }
      solver.solve(state);
      solver.saveCheckpoint();
    }
  }
  double sum = 0;
  for (int w : new_parts) {
    state.push_back(w);
    sum += solver.solve(state).objective;
  }
  return sum;
}

}  // namespace baustelle
