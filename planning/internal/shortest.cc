#include "planning/internal/shortest.h"

#include "maps/big_buffer.h"
#include "herd/planning/planner.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <queue>
#include <unordered_map>
#include <utility>

namespace herd::planning::internal {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

struct Move {
  int d[3]{0, 0, 0};
  float cost{0.0f};  // in cells
  int n_req{0};
  int req[6][3]{};  // cells the move crosses, relative to its origin
  Move(int dx, int dy, int dz) : d{dx, dy, dz}, cost(static_cast<float>(std::sqrt(double(dx * dx + dy * dy + dz * dz)))) {}
};

std::vector<Move> moves(int dim) {
  std::vector<Move> out;
  if (dim == 2) {
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const int ax = std::abs(dx), ay = std::abs(dy);
        if (ax + ay == 0 || ax + ay == 4 || (ax == 2 && ay == 0) || (ay == 2 && ax == 0)) continue;
        Move m(dx, dy, 0);
        const int sx = dx > 0 ? 1 : dx < 0 ? -1 : 0, sy = dy > 0 ? 1 : dy < 0 ? -1 : 0;
        auto add = [&](int x, int y) {
          m.req[m.n_req][0] = x;
          m.req[m.n_req][1] = y;
          m.req[m.n_req][2] = 0;
          ++m.n_req;
        };
        if (ax == 1 && ay == 1) {
          add(sx, 0);
          add(0, sy);
        } else if (ax == 2) {
          add(sx, 0);
          add(sx, sy);
        } else if (ay == 2) {
          add(0, sy);
          add(sx, sy);
        }
        out.push_back(m);
      }
    return out;
  }
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        Move m(dx, dy, dz);
        // Every partial move (each component either 0 or the move's) must be open: no squeezing past an edge.
        for (int mask = 1; mask < 7; ++mask) {
          const int e[3] = {mask & 1 ? dx : 0, mask & 2 ? dy : 0, mask & 4 ? dz : 0};
          if ((e[0] == 0 && e[1] == 0 && e[2] == 0) || (e[0] == dx && e[1] == dy && e[2] == dz)) continue;
          bool dup = false;
          for (int r = 0; r < m.n_req; ++r) dup = dup || (m.req[r][0] == e[0] && m.req[r][1] == e[1] && m.req[r][2] == e[2]);
          if (dup) continue;
          for (int a = 0; a < 3; ++a) m.req[m.n_req][a] = e[a];
          ++m.n_req;
        }
        out.push_back(m);
      }
  return out;
}

// A grid-sized array of zeros whose pages are mapped only when touched (huge pages where the kernel allows), so
// that a search pays for the cells it reaches, not for the map.
template <typename T>
using Zeroed = maps::BigBuffer<T>;

// Open list of the A*: a consistent heuristic pops f in non-decreasing order, so buckets of width `width` [m]
// replace a binary heap (O(1) pushes and pops); last in, first out within a bucket. Pops are in f order to
// within `width`, so the chain found is at most `width` longer than the grid's shortest.
class BucketQueue {
 public:
  BucketQueue(double f0, double width) : f0_(f0), inv_width_(1.0 / width) {}
  void push(double f, std::uint32_t i) {
    std::size_t b = f <= f0_ ? 0 : static_cast<std::size_t>((f - f0_) * inv_width_);
    b = std::max(b, current_);
    if (b >= buckets_.size()) buckets_.resize(b + 1);
    buckets_[b].push_back(i);
  }
  bool pop(std::uint32_t* i) {
    while (current_ < buckets_.size() && buckets_[current_].empty()) ++current_;
    if (current_ >= buckets_.size()) return false;
    *i = buckets_[current_].back();
    buckets_[current_].pop_back();
    return true;
  }

 private:
  double f0_, inv_width_;
  std::size_t current_{0};
  std::vector<std::vector<std::uint32_t>> buckets_;
};

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& x) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (!(l2 > 0.0)) return a;
  return a + ab * std::clamp((x - a).dot(ab) / l2, 0.0, 1.0);
}

// Drops vertices that lie on the segment between their neighbours (within `eps` [m]).
void drop_collinear(std::vector<Eigen::Vector3d>& p, double eps) {
  if (p.size() < 3) return;
  std::vector<Eigen::Vector3d> out{p.front()};
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    if ((closest_on_segment(out.back(), p[i + 1], p[i]) - p[i]).norm() > eps) out.push_back(p[i]);
  }
  out.push_back(p.back());
  p = std::move(out);
}

}  // namespace

SegmentCheck::SegmentCheck(const maps::World& world, double radius, double step)
    : world_(world), radius_(radius), step_(step), lipschitz_(std::sqrt(static_cast<double>(world.dimension()))) {}

bool SegmentCheck::clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  ++segments_;
  const double length = (b - a).norm();
  if (!(length > 0.0)) return slack(a) >= 0.0;
  double t = 0.0;
  while (true) {
    const double s = slack(a + (b - a) * (t / length));
    if (s < 0.0) return false;
    if (t >= length) return true;
    t = std::min(length, t + std::max(step_, s / lipschitz_));
  }
}

namespace {

// How one A* over a ClearanceGrid runs.
struct SearchSpec {
  double open_clearance{0.0};  // a cell is open iff its clearance >= this
  bool link_by_sight{true};    // start/goal join the open cells within 2 cells that they see; else their own cells
  // Optional corridor: only fine cells whose cell of `coarse` (ratio fine cells per coarse cell) is marked.
  const ClearanceGrid* coarse{nullptr};
  int ratio{1};
  const std::vector<std::uint8_t>* corridor{nullptr};
  // Not linking by sight (the coarse search): the 3 x 3 (x 3) blocks of cells around the start's and the goal's
  // cell count as open, so that the optimistic search cannot miss the fine links (within two fine cells).
  bool open_near_endpoints{false};
  // The goal-side flood that runs in turns with the search (fine searches); may prove that there is no chain.
  class GoalFlood* flood{nullptr};
  const std::function<bool()>* stop{nullptr};  // polled every 256 expansions; true ends the search (stopped)
};

// Breadth-first flood of the open cells (clearance >= radius, face-adjacent: the search's connectivity) from the
// goal's links, one cell a step, run in turns with the A*. When it runs out of cells before it reaches a link of
// the start, the goal's side holds no chain to the start: the search stops at once instead of exhausting the start's
// side (on a refusal the cost is about twice the smaller side, not the whole reachable map).
class GoalFlood {
 public:
  GoalFlood(const ClearanceGrid& grid, const std::vector<EndpointLink>& goal_links,
            const std::vector<EndpointLink>& start_links, double radius)
      : grid_(grid), radius_(radius), state_(grid.size()) {
    for (const EndpointLink& l : start_links)
      if (l.value >= radius_ && grid_.clearance(l.cell) >= radius_) state_[l.cell] = 2;
    for (const EndpointLink& l : goal_links) {
      if (!(l.value >= radius_) || !(grid_.clearance(l.cell) >= radius_)) continue;
      visit(l.cell);
    }
    if (queue_.empty()) exhausted_ = true;
  }
  bool exhausted() const { return exhausted_; }  // true: no chain joins the start's links to the goal's
  bool met() const { return met_; }              // true: the flood reached a link of the start
  void step() {
    if (exhausted_ || met_) return;
    if (head_ == queue_.size()) {
      exhausted_ = true;
      return;
    }
    const std::uint32_t i = queue_[head_++];
    grid_.for_each_face_neighbour(i, [&](std::uint32_t n) {
      if (met_ || state_[n] == 1 || state_[n] == 3) return;
      if (grid_.clearance(n) >= radius_) {
        visit(n);
      } else if (state_[n] == 0) {
        state_[n] = 3;  // blocked
      }
    });
    if (!met_ && head_ == queue_.size()) exhausted_ = true;
  }

 private:
  void visit(std::uint32_t i) {
    if (state_[i] == 2) met_ = true;
    state_[i] = 1;
    queue_.push_back(i);
  }
  const ClearanceGrid& grid_;
  double radius_;
  Zeroed<std::uint8_t> state_;  // 0 unseen, 1 visited, 2 a start link not yet visited, 3 blocked
  std::vector<std::uint32_t> queue_;
  std::size_t head_{0};
  bool exhausted_{false}, met_{false};
};

// The A* over a ClearanceGrid, its stages as methods over the search's state: link the endpoints, expand cells
// (the stop poll, the goal-side flood, the goal offered, the moves relaxed), trace the chain.
class CellSearch {
 public:
  CellSearch(const ClearanceGrid& grid, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
             const SearchSpec& spec, SearchStats& st, std::uint32_t s_cell, std::uint32_t g_cell)
      : grid_(grid), start_(start), goal_(goal), spec_(spec), st_(st), s_cell_(s_cell), g_cell_(g_cell), dim_(grid.dimension()),
        n_{grid.count(0), grid.count(1), grid.count(2)}, cell_(grid.cell()), state_(grid.size()), cost_(grid.size()),
        parent_(grid.size()), goal_cells_((goal - grid.center(0)) / cell_),
        open_((start - goal).norm() - 4.0 * cell_, 0.25 * cell_), mv_(moves(dim_)) {
    grid.coords(s_cell, sc_);
    grid.coords(g_cell, gc_);
  }

  // The chain of cell indices from the start's side to the goal's, or empty if none.
  std::vector<std::uint32_t> run() {
    if (!link_endpoints()) return {};
    std::uint32_t i = 0;
    while (open_.pop(&i)) {
      if (i == goal_node()) return chain();
      if (state_[i] == 3) continue;
      if (!expand(i)) return {};
    }
    return {};
  }

 private:
  std::uint32_t goal_node() const { return static_cast<std::uint32_t>(grid_.size()); }
  bool inside(const int c[3]) const {
    return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < n_[0] && c[1] < n_[1] && c[2] < n_[2];
  }
  bool in_corridor(const int c[3]) const {
    if (!spec_.corridor) return true;
    return (*spec_.corridor)[spec_.coarse->index(c[0] / spec_.ratio, c[1] / spec_.ratio, c[2] / spec_.ratio)] != 0;
  }
  bool near_endpoint(const int c[3]) const {
    if (!spec_.open_near_endpoints) return false;
    auto near = [&](const int e[3]) {
      return std::abs(c[0] - e[0]) <= 1 && std::abs(c[1] - e[1]) <= 1 && std::abs(c[2] - e[2]) <= 1;
    };
    return near(sc_) || near(gc_);
  }
  bool open_at(std::uint32_t i, const int c[3]) {
    if (state_[i] == 0)
      state_[i] = in_corridor(c) && (near_endpoint(c) || grid_.clearance(i) >= spec_.open_clearance) ? 1 : 2;
    return state_[i] != 2;
  }
  bool open_cell(std::uint32_t i) {
    int c[3];
    grid_.coords(i, c);
    return open_at(i, c);
  }
  // Straight-line distance to the goal from integer cell coordinates [m].
  float h_at(const int c[3]) const {
    const double dx = c[0] - goal_cells_.x(), dy = c[1] - goal_cells_.y(),
                 dz = dim_ == 3 ? c[2] - goal_cells_.z() : 0.0;
    return static_cast<float>(cell_ * std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  float h(std::uint32_t i) const {
    int c[3];
    grid_.coords(i, c);
    return h_at(c);
  }
  bool better(std::uint32_t i, float g) const { return parent_[i] == 0 || g < cost_[i]; }

  void seed(std::uint32_t c) {
    const float g0 = static_cast<float>((grid_.center(c) - start_).norm());
    if (better(c, g0)) {
      cost_[c] = g0;
      parent_[c] = c + 1;
      open_.push(g0 + h(c), c);
    }
  }

  // Seeds the start's open cells and marks the goal's; false when the goal has none.
  bool link_endpoints() {
    if (spec_.link_by_sight) {
      // The same links as the widest route (endpoint_links), so that both agree on which radii connect.
      for (const EndpointLink& l : endpoint_links(grid_, start_))
        if (l.value >= spec_.open_clearance && open_cell(l.cell)) seed(l.cell);
      for (const EndpointLink& l : endpoint_links(grid_, goal_))
        if (l.value >= spec_.open_clearance && open_cell(l.cell)) terminal_[l.cell] = h(l.cell);
    } else {
      if (open_cell(s_cell_)) seed(s_cell_);
      if (open_cell(g_cell_)) terminal_[g_cell_] = h(g_cell_);
    }
    return !terminal_.empty();
  }

  // Closes cell i and relaxes its moves; false when the search must end (stopped, or proven to find nothing).
  bool expand(std::uint32_t i) {
    state_[i] = 3;
    ++st_.expanded;
    if (spec_.stop && *spec_.stop && (st_.expanded & 255u) == 1u && (*spec_.stop)()) {
      st_.stopped = true;
      return false;
    }
    if (spec_.flood != nullptr && !spec_.flood->met()) {
      spec_.flood->step();
      if (spec_.flood->exhausted()) {
        st_.proven_none = true;
        return false;
      }
    }
    int c[3];
    grid_.coords(i, c);
    offer_goal(i, c);
    for (const Move& m : mv_) relax(i, c, m);
    return true;
  }

  // A goal link within two cells of the goal's cell: the goal node queued at the cost through it.
  void offer_goal(std::uint32_t i, const int c[3]) {
    if (std::abs(c[0] - gc_[0]) > 2 || std::abs(c[1] - gc_[1]) > 2 || std::abs(c[2] - gc_[2]) > 2) return;
    const auto it = terminal_.find(i);
    if (it != terminal_.end() && cost_[i] + it->second < best_) {
      best_ = cost_[i] + it->second;
      best_terminal_ = i;
      open_.push(best_, goal_node());
    }
  }

  // The move m from cell i (at c): taken when its target and the cells it crosses are open and it improves.
  void relax(std::uint32_t i, const int c[3], const Move& m) {
    const int cn[3] = {c[0] + m.d[0], c[1] + m.d[1], c[2] + m.d[2]};
    if (!inside(cn)) return;
    const std::uint32_t nb = grid_.index(cn[0], cn[1], cn[2]);
    if (state_[nb] >= 2) return;
    const float ng = cost_[i] + m.cost * static_cast<float>(cell_);
    if (!better(nb, ng)) return;
    if (!open_at(nb, cn)) return;
    for (int r = 0; r < m.n_req; ++r) {
      const int cr[3] = {c[0] + m.req[r][0], c[1] + m.req[r][1], c[2] + m.req[r][2]};
      if (!open_at(grid_.index(cr[0], cr[1], cr[2]), cr)) return;
    }
    cost_[nb] = ng;
    parent_[nb] = i + 1;
    open_.push(ng + h_at(cn), nb);
  }

  // The parents followed back from the best goal link, start side first.
  std::vector<std::uint32_t> chain() const {
    std::vector<std::uint32_t> out;
    for (std::uint32_t j = best_terminal_;; j = parent_[j] - 1) {
      out.push_back(j);
      if (parent_[j] == j + 1) break;
    }
    std::reverse(out.begin(), out.end());
    return out;
  }

  const ClearanceGrid& grid_;
  const Eigen::Vector3d start_, goal_;
  const SearchSpec& spec_;
  SearchStats& st_;
  const std::uint32_t s_cell_, g_cell_;
  const int dim_;
  const int n_[3];
  const double cell_;
  int sc_[3]{}, gc_[3]{};
  Zeroed<std::uint8_t> state_;    // 0 unknown, 1 open, 2 blocked (or outside the corridor), 3 closed (expanded)
  Zeroed<float> cost_;            // valid where parent != 0 [m]
  Zeroed<std::uint32_t> parent_;  // parent index + 1; 0 = not reached
  const Eigen::Vector3d goal_cells_;  // the goal in cell units from the centre of cell 0
  BucketQueue open_;
  const std::vector<Move> mv_;
  std::unordered_map<std::uint32_t, float> terminal_;  // goal links: cell -> its heuristic [m]
  float best_{std::numeric_limits<float>::infinity()};
  std::uint32_t best_terminal_{kNone};
};

// The A*: the chain of cell indices from the start's side to the goal's, or empty if none.
std::vector<std::uint32_t> search_cells(const ClearanceGrid& grid, const Eigen::Vector3d& start,
                                        const Eigen::Vector3d& goal, const SearchSpec& spec, SearchStats& st) {
  const auto s_cell = grid.index_of(start), g_cell = grid.index_of(goal);
  if (!s_cell || !g_cell) return {};
  return CellSearch(grid, start, goal, spec, st, *s_cell, *g_cell).run();
}

}  // namespace

std::optional<std::vector<Eigen::Vector3d>> grid_shortest(const ClearanceGrid& grid, const SegmentCheck& check,
                                                          const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                                          SearchStats* stats, const std::function<bool()>& stop) {
  SearchStats local;
  SearchStats& st = stats ? *stats : local;
  if (check.clear(start, goal)) {
    st.direct = true;
    return std::vector<Eigen::Vector3d>{start, goal};
  }
  const int dim = grid.dimension();
  const double radius = check.radius();
  // Cell values and link values are floats: the threshold is the largest float not above the radius, so that a
  // value equal to the radius (a radius shrunk to the room at start or goal) counts as open, as in the widest route.
  float threshold = static_cast<float>(radius);
  if (static_cast<double>(threshold) > radius) threshold = std::nextafter(threshold, -1.0f);
  SearchSpec fine;
  fine.open_clearance = threshold;
  GoalFlood flood(grid, endpoint_links(grid, goal), endpoint_links(grid, start), threshold);
  if (flood.exhausted()) return std::nullopt;  // the goal joins no open cell
  fine.flood = &flood;
  fine.stop = &stop;
  std::vector<std::uint32_t> chain;
  // Coarse to fine: an optimistic search on cells `ratio` times larger picks the way round the obstacles (a
  // coarse cell is open if any point of it might keep the radius clear, so it misses no passage), then the
  // exact search runs only in a corridor two coarse cells either side of that chain. Should the corridor hold
  // no route (the coarse chain squeezed through a passage that is too narrow after all), the exact search runs
  // on the whole grid.
  const int ratio = std::clamp(static_cast<int>(std::floor(radius / (8.0 * grid.cell()))), 1, 4);
  std::vector<std::uint8_t> corridor;
  if (ratio >= 2) {
    const ClearanceGrid coarse(grid.world(), ratio * grid.cell());
    if (coarse.cell() == ratio * grid.cell()) {
      const double field_error = grid.world().resolution() * std::sqrt(static_cast<double>(dim)) / 2.0;
      SearchSpec optimistic;
      optimistic.open_clearance = radius - coarse.cell() * std::sqrt(static_cast<double>(dim)) / 2.0 - field_error;
      optimistic.link_by_sight = false;
      optimistic.open_near_endpoints = true;
      optimistic.stop = &stop;
      SearchStats coarse_stats;
      const std::vector<std::uint32_t> rough = search_cells(coarse, start, goal, optimistic, coarse_stats);
      st.expanded += coarse_stats.expanded;
      st.stopped = coarse_stats.stopped;
      if (rough.empty()) return std::nullopt;  // not even the optimistic grid connects start and goal
      corridor.assign(coarse.size(), 0);
      const int kz = dim == 3 ? 2 : 0;
      const int cn[3] = {coarse.count(0), coarse.count(1), coarse.count(2)};
      for (const std::uint32_t c : rough) {
        int cc[3];
        coarse.coords(c, cc);
        const int ci = cc[0], cj = cc[1], ck = cc[2];
        for (int dk = -kz; dk <= kz; ++dk)
          for (int dj = -2; dj <= 2; ++dj)
            for (int di = -2; di <= 2; ++di) {
              const int a = ci + di, b = cj + dj, k = ck + dk;
              if (a >= 0 && b >= 0 && k >= 0 && a < cn[0] && b < cn[1] && k < cn[2]) corridor[coarse.index(a, b, k)] = 1;
            }
      }
      SearchSpec narrow = fine;
      narrow.coarse = &coarse;
      narrow.ratio = ratio;
      narrow.corridor = &corridor;
      chain = search_cells(grid, start, goal, narrow, st);
      if (st.proven_none || st.stopped) return std::nullopt;
    }
  }
  if (chain.empty()) chain = search_cells(grid, start, goal, fine, st);
  st.proven_none = st.proven_none || (chain.empty() && !st.stopped);
  if (chain.empty()) return std::nullopt;
  std::vector<Eigen::Vector3d> route{start};
  for (const std::uint32_t c : chain) route.push_back(grid.center(c));
  route.push_back(goal);
  drop_collinear(route, 1e-9);
  return route;
}

std::vector<Eigen::Vector3d> shortcut(const std::vector<Eigen::Vector3d>& route, const SegmentCheck& check) {
  if (route.size() < 3) return route;
  const std::size_t n = route.size();
  std::vector<Eigen::Vector3d> out{route.front()};
  std::size_t i = 0;
  while (i + 1 < n) {
    std::size_t lo = i + 1, hi = n;  // lo: seen from i (or i's next vertex); hi: first known unseen
    std::size_t stride = 1;
    while (lo + 1 < n) {
      const std::size_t probe = std::min(n - 1, lo + stride);
      if (check.clear(route[i], route[probe])) {
        lo = probe;
        stride *= 2;
      } else {
        hi = probe;
        break;
      }
    }
    while (hi < n && hi - lo > 1) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (check.clear(route[i], route[mid])) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    out.push_back(route[lo]);
    i = lo;
  }
  return out;
}

std::vector<Eigen::Vector3d> tighten(std::vector<Eigen::Vector3d> pts, const SegmentCheck& check, double spacing,
                                     const TightenParams& params) {
  if (pts.size() < 3) return pts;
  const std::uint64_t checks0 = check.segments();
  auto within_budget = [&] { return check.segments() - checks0 < params.max_segment_checks; };
  const double min_gap = 1e-3;
  for (int level = 0; level <= params.levels && within_budget(); ++level) {
    if (level > 0) {
      // Points on both sides of every sharp bend (turning by more than kBend), spacing * tan(turn / 2) from it
      // (where a single bend's segments touch a circle of radius `spacing`), so that the polyline can wrap the
      // bend's rounded corner; gentle bends are left as they are.
      constexpr double kBend = 0.2;  // [rad]: a bend of 0.2 rad round a circle of radius r is r * 7e-4 too long
      std::vector<Eigen::Vector3d> refined{pts.front()};
      std::vector<double> along(pts.size(), 0.0);  // insertion distance at each vertex (0: none)
      bool any = false;
      for (std::size_t v = 1; v + 1 < pts.size(); ++v) {
        const Eigen::Vector3d u = (pts[v] - pts[v - 1]).normalized(), w = (pts[v + 1] - pts[v]).normalized();
        const double turn = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
        if (turn > kBend) {
          along[v] = spacing * std::tan(std::min(turn, 2.8) / 2.0);
          any = true;
        }
      }
      if (!any) break;
      for (std::size_t v = 1; v < pts.size(); ++v) {
        const Eigen::Vector3d a = pts[v - 1], b = pts[v];
        const double len = (b - a).norm();
        const double ta = std::min(along[v - 1], len / 3.0), tb = std::min(along[v], len / 3.0);
        if (ta > min_gap) refined.push_back(a + (b - a) * (ta / len));
        if (tb > min_gap) refined.push_back(b - (b - a) * (tb / len));
        refined.push_back(b);
      }
      pts = std::move(refined);
    }
    for (int pass = 0; pass < params.max_passes && within_budget(); ++pass) {
      double gain = 0.0;
      for (std::size_t v = 1; v + 1 < pts.size();) {
        const Eigen::Vector3d a = pts[v - 1], x = pts[v], b = pts[v + 1];
        const double before = (a - x).norm() + (x - b).norm();
        // Level 0: a vertex whose neighbours see each other goes. Later levels keep the points they inserted
        // (each lies on the chord of its neighbours until the bend next to it moves).
        if (level == 0 && check.clear(a, b)) {
          gain += before - (b - a).norm();
          pts.erase(pts.begin() + static_cast<std::ptrdiff_t>(v));
          continue;
        }
        // Towards the nearest point of the chord, as far as both segments stay clear.
        const Eigen::Vector3d q = closest_on_segment(a, b, x);
        double lo = 0.0, hi = 1.0;
        for (int it = 0; it < 8; ++it) {
          const double mid = 0.5 * (lo + hi);
          const Eigen::Vector3d y = x + (q - x) * mid;
          if (check.clear(a, y) && check.clear(y, b)) {
            lo = mid;
          } else {
            hi = mid;
          }
        }
        if (lo > 0.0) {
          const Eigen::Vector3d y = x + (q - x) * lo;
          gain += before - ((a - y).norm() + (y - b).norm());
          pts[v] = y;
        }
        ++v;
      }
      if (gain < params.tolerance) break;
    }
  }
  // Points that ended up on the chord of their neighbours go.
  for (std::size_t v = 1; v + 1 < pts.size();) {
    if (check.clear(pts[v - 1], pts[v + 1])) {
      pts.erase(pts.begin() + static_cast<std::ptrdiff_t>(v));
    } else {
      ++v;
    }
  }
  drop_collinear(pts, 1e-9 * std::max(1.0, polyline_length(pts)));
  return pts;
}

}  // namespace herd::planning::internal
