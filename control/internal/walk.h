// The per-sheep part of a cell's evaluation (control/flocking.cc) in one lane set of control/internal/lanes.h:
// flocking.cc includes this file once per set (no include guard) with HERD_WALK_SET the Simd, HERD_WALK_NS
// its namespace and HERD_WALK_TARGET its function attribute. Each lane adds the same groups in the same order as a
// walk of its sheep alone, so the sums do not depend on the set or its width. Internal: not installed.

template <>
struct RepulsionTree::Walk<Simd::HERD_WALK_SET> {
  using Lanes = lanes::HERD_WALK_NS::Lanes;
  static constexpr int kWidth = lanes::HERD_WALK_NS::kWidth;

  // kWidth sheep at consecutive tree positions walked together: positions [m], the first position, the valid lanes.
  struct Batch {
    Lanes x, y, z;
    int first{0};
    int valid{0};  //!< bit l: lane l holds a sheep
  };

  // The lanes' sums: the repulsion [1/m^2], the error bound E of the groups used [1/m^2] and a lower bound A_lo on
  // A_i [1/m^2] (exact pairs' 1/d^2, each group's AM-HM bound N/(|x - c|^2 + B_2/N) or less).
  struct Sums {
    Lanes fx, fy, fz, bound, scale;
  };

  HERD_WALK_TARGET static Sums zero() {
    using namespace lanes::HERD_WALK_NS;
    return Sums{set1(0.0), set1(0.0), set1(0.0), set1(0.0), set1(0.0)};
  }

  // The cell's sheep, kWidth at a time: the local expansion `local` and the cell's bound and A_lo, then each sheep's
  // near pairs and undecided walks. A sheep whose bound E exceeds tau A_lo (A_lo <= A_i) is summed again by the
  // strict walk from the root.
  template <int kDim>
  HERD_WALK_TARGET static void sheep(RepulsionTree* t, const Node& cell, const Local& local,
                                     const std::vector<int>& near, const std::vector<int>& undecided,
                                     double cell_bound, double cell_scale) {
    using namespace lanes::HERD_WALK_NS;
    for (int first = cell.begin; first < cell.end; first += kWidth) {
      const int count = std::min(kWidth, cell.end - first);
      const Batch bt = batch(*t, first, count);
      alignas(64) double fx[kWidth] = {}, fy[kWidth] = {}, fz[kWidth] = {};
      for (int l = 0; l < count; ++l) {
        const auto k = static_cast<std::size_t>(first + l);  // the sheep's position, in tree order
        const Vec3 f = local.template at<kDim>(Vec3(t->xs_[k], t->ys_[k], t->zs_[k]) - cell.centroid);
        fx[l] = f.x();
        fy[l] = f.y();
        fz[l] = f.z();
      }
      Sums sums{load(fx), load(fy), load(fz), set1(cell_bound), set1(cell_scale)};
      for (int id : near) {
        const Node& nd = t->nodes_[static_cast<std::size_t>(id)];
        pairs<kDim>(*t, bt, nd.begin, nd.end, bt.valid, &sums);
      }
      for (int id : undecided) walk<false, kDim>(*t, id, bt, bt.valid, &sums);
      const int fail = bits(gt(sums.bound, set1(t->tolerance_) * sums.scale)) & bt.valid;
      if (fail != 0) {
        Sums strict = zero();
        walk<true, kDim>(*t, 0, bt, fail, &strict);
        const Lanes m = lane_mask(fail);
        sums.fx = select(m, strict.fx, sums.fx);
        sums.fy = select(m, strict.fy, sums.fy);
        sums.fz = select(m, strict.fz, sums.fz);
        sums.bound = select(m, strict.bound, sums.bound);
      }
      alignas(64) double bound[kWidth];
      store(sums.fx, fx);
      store(sums.fy, fy);
      store(sums.fz, fz);
      store(sums.bound, bound);
      for (int l = 0; l < count; ++l) {
        const auto i = static_cast<std::size_t>(t->order_[static_cast<std::size_t>(first + l)]);
        t->field_[i] = Vec3(fx[l], fy[l], fz[l]);
        t->bound_[i] = bound[l];
      }
    }
  }

  // The cell's shared walk: use(node, r, R, error) for the groups every sheep of it takes through the local
  // expansion, near(id) for the leaves every sheep must open (summed pair by pair), undecided(id) for the rest
  // (walked by each sheep with the per-sheep rule), in depth-first order. A node's children are decided together,
  // one lane each (decide()); every lane does the scalar rule's operations, so the calls do not depend on the set.
  template <class Use, class Near, class Undecided>
  HERD_WALK_TARGET static void cells(const RepulsionTree& t, const Node& cell, Use& use, Near& near,
                                     Undecided& undecided) {
    Decisions d;
    decide(t, cell, 0, 1, &d);
    dispatch(t, cell, 0, d, 0, use, near, undecided);
  }

  // decide() for nodes first, first + 1, ...: bit l of accept/open for node first + l, its r = z - c [m], R [m] and
  // error [1/m^2] (when accepted).
  struct Decisions {
    int accept{0}, open{0};
    alignas(64) double rx[kWidth], ry[kWidth], rz[kWidth], R[kWidth], err[kWidth];
  };

  // Node `id` (lane l of d): taken, opened (its children decided and dispatched in order, or a leaf: near) or left
  // undecided.
  template <class Use, class Near, class Undecided>
  HERD_WALK_TARGET static void dispatch(const RepulsionTree& t, const Node& cell, int id, const Decisions& d, int l,
                                        Use& use, Near& near, Undecided& undecided) {
    const Node& nd = t.nodes_[static_cast<std::size_t>(id)];
    if ((d.accept >> l) & 1) {
      use(nd, Vec3(d.rx[l], d.ry[l], d.rz[l]), d.R[l], d.err[l]);
    } else if (((d.open >> l) & 1) == 0) {
      undecided(id);
    } else if (nd.children == 0) {
      near(id);
    } else {
      for (int first = 0; first < nd.children; first += kWidth) {
        const int count = std::min(kWidth, nd.children - first);
        Decisions kids;
        decide(t, cell, nd.first_child + first, count, &kids);
        for (int c = 0; c < count; ++c) dispatch(t, cell, nd.first_child + first + c, kids, c, use, near, undecided);
      }
    }
  }

  // Whether group g (R = |z - c| from the cell's centroid z, radius a) is used whole for the cell: no pair closer than
  // max(r_c, d_min), and its monopole error (at R - a or more from c) plus the truncation of its field's second-order
  // expansion about z, times (R + a)^2 + B_2/N (AM-HM: N over it is at most the group's sum of 1/d^2 at every sheep
  // of the cell), at most tau_l; error N (q (rho beta^2 + h(beta))/(R - a)^2 + h(a/R)/R^2), beta = b/(R - a)
  // [1/m^2]. Else opened by every sheep of the cell when R + a < r_open. For the `count` nodes from `first`.
  HERD_WALK_TARGET static void decide(const RepulsionTree& t, const Node& cell, int first, int count, Decisions* d) {
    using namespace lanes::HERD_WALK_NS;
    const Node* g = &t.nodes_[static_cast<std::size_t>(first)];  // nodes first .. first + count - 1, a lane each
    const Lanes a = set1(cell.b), B = gather([&](int l) { return g[l].b; }, count),
                n = gather([&](int l) { return g[l].count; }, count);
    const Lanes rx = set1(cell.centroid.x()) - gather([&](int l) { return g[l].centroid.x(); }, count),
                ry = set1(cell.centroid.y()) - gather([&](int l) { return g[l].centroid.y(); }, count),
                rz = set1(cell.centroid.z()) - gather([&](int l) { return g[l].centroid.z(); }, count);
    const Lanes R = sqrt(rx * rx + ry * ry + rz * rz);
    const int valid = (1 << count) - 1;
    const int far = ge_bits(R - a - B, set1(t.far_));
    const Lanes b2sum = gather([&](int l) { return g[l].b2sum; }, count);
    const Lanes Rn = R - a, beta = B / Rn, alpha = a / R, span = (R + a) * (R + a) + b2sum / n;
    const Lanes q = gather([&](int l) { return g[l].q; }, count), rho = gather([&](int l) { return g[l].rho; }, count);
    const Lanes rel = q * (rho * beta * beta + tail(beta)) / (Rn * Rn) + tail(alpha) / (R * R);
    d->accept = far & ~bits(gt(rel * span, set1(t.loose_))) & valid;
    d->open = bits(gt(gather([&](int l) { return g[l].open; }, count), R + a)) & valid;
    store(rx, d->rx);
    store(ry, d->ry);
    store(rz, d->rz);
    store(R, d->R);
    store(n * rel, d->err);
  }

  // local_error_bound, lane by lane.
  HERD_WALK_TARGET static Lanes tail(const Lanes& x) {
    using namespace lanes::HERD_WALK_NS;
    return x * x * x * (set1(4.0) - set1(3.0) * x) / ((set1(1.0) - x) * (set1(1.0) - x));
  }

  // herder_repulsion (flocking.h): each lane does repulsion_velocity's operations for its sheep, in its order.
  HERD_WALK_TARGET static void herders(const std::vector<Vec3>& sheep, const int* index, std::size_t count,
                                       const std::vector<Vec3>& dogs, double gain, double min_distance, Vec3* out) {
    using namespace lanes::HERD_WALK_NS;
    const Lanes lo = set1(min_distance), g = set1(gain);
    for (std::size_t first = 0; first < count; first += kWidth) {
      const std::size_t valid = std::min<std::size_t>(kWidth, count - first);
      alignas(64) double x[kWidth], y[kWidth], z[kWidth];
      for (std::size_t l = 0; l < static_cast<std::size_t>(kWidth); ++l) {
        const std::size_t k = first + (l < valid ? l : 0);
        const Vec3& s = sheep[index != nullptr ? static_cast<std::size_t>(index[k]) : k];
        x[l] = s.x();
        y[l] = s.y();
        z[l] = s.z();
      }
      const Lanes sx = load(x), sy = load(y), sz = load(z);
      Lanes vx = set1(0.0), vy = set1(0.0), vz = set1(0.0);
      for (const Vec3& d : dogs) {  // e/|e|^3, |e| at least d_min
        const Lanes ex = sx - set1(d.x()), ey = sy - set1(d.y()), ez = sz - set1(d.z());
        const Lanes dist = max(sqrt(ex * ex + ey * ey + ez * ez), lo), cube = dist * dist * dist;
        vx = vx + ex / cube;
        vy = vy + ey / cube;
        vz = vz + ez / cube;
      }
      store(g * vx, x);
      store(g * vy, y);
      store(g * vz, z);
      for (std::size_t l = 0; l < valid; ++l) out[first + l] = Vec3(x[l], y[l], z[l]);
    }
  }

  // within_reach (flocking.h), or any_within_reach (kAny): each lane does the scalar test's operations for its sheep.
  template <bool kAny>
  HERD_WALK_TARGET static void reach(const Vec3* s0, const Vec3* s1, std::size_t count, const std::vector<Vec3>& h0,
                                     const std::vector<Vec3>& h1, double reach, char* out) {
    using namespace lanes::HERD_WALK_NS;
    const std::size_t m = h0.size();
    const Lanes zero = set1(0.0), r = set1(reach), margin = set1(1.5);
    for (std::size_t first = 0; first < count; first += kWidth) {
      const std::size_t valid = std::min<std::size_t>(kWidth, count - first);
      alignas(64) double p[6][kWidth];  // x, y, z at the start, then at the end of the step [m]
      for (std::size_t l = 0; l < static_cast<std::size_t>(kWidth); ++l) {
        const std::size_t k = first + (l < valid ? l : 0);
        for (int a = 0; a < 3; ++a) {
          p[a][l] = s0[k][a];
          p[3 + a][l] = s1[k][a];
        }
      }
      const Lanes b0[3] = {load(p[0]), load(p[1]), load(p[2])}, b1[3] = {load(p[3]), load(p[4]), load(p[5])};
      int kept = 0;  // bit l: some pair of lane l's sheep is kept
      for (std::size_t a = 0; a < m; ++a) {
        int apart = 0;  // bit l: lane l's sheep stays apart from herder a along some axis
        for (int j = 0; j < 3; ++j) {
          const Lanes d0 = b0[j] - set1(h0[a][j]), dd = (b1[j] - set1(h1[a][j])) - d0;
          const Lanes ad0 = max(d0, zero - d0), add = max(dd, zero - dd);  // |.|
          apart |= bits(gt(ad0, margin * (r + add)));
        }
        kept |= ~apart;
        if (!kAny)
          for (std::size_t l = 0; l < valid; ++l) out[(first + l) * m + a] = ((apart >> l) & 1) == 0;
      }
      if (kAny)
        for (std::size_t l = 0; l < valid; ++l) out[first + l] = (kept >> l) & 1;
    }
  }

  // The batch of the `count` (1 to kWidth) sheep at tree positions first, first + 1, ...; the unused lanes repeat
  // the first sheep and are masked out.
  HERD_WALK_TARGET static Batch batch(const RepulsionTree& t, int first, int count) {
    using namespace lanes::HERD_WALK_NS;
    alignas(64) double x[kWidth], y[kWidth], z[kWidth];
    for (int l = 0; l < kWidth; ++l) {
      const auto u = static_cast<std::size_t>(first + (l < count ? l : 0));
      x[l] = t.xs_[u];
      y[l] = t.ys_[u];
      z[l] = t.zs_[u];
    }
    return Batch{load(x), load(y), load(z), first, (1 << count) - 1};
  }

  // The per-sheep walk from node `start` for the batch's lanes in `active`, with the loose opening radius or the
  // strict one: a node at R is used whole by a lane with R^2 >= open2, a leaf is summed pair by pair by the lanes
  // that reach it.
  template <bool kStrict, int kDim>
  HERD_WALK_TARGET static void walk(const RepulsionTree& t, int start, const Batch& bt, int active, Sums* sums) {
    using namespace lanes::HERD_WALK_NS;
    struct Item {
      int node, lanes;  // lanes: bit l for lane l
    };
    std::array<Item, 8 * kMaxDepth + 8> stack;
    int top = 0;
    stack[static_cast<std::size_t>(top++)] = Item{start, active};
    Sums acc = *sums;  // in registers for the walk
    while (top > 0) {
      const Item it = stack[static_cast<std::size_t>(--top)];
      const Node& nd = t.nodes_[static_cast<std::size_t>(it.node)];
      const Lanes ex = bt.x - set1(nd.centroid.x()), ey = bt.y - set1(nd.centroid.y()),
                  ez = kDim == 3 ? bt.z - set1(nd.centroid.z()) : set1(0.0);
      const Lanes R2 = kDim == 3 ? ex * ex + ey * ey + ez * ez : ex * ex + ey * ey;
      const int take = ge_bits(R2, set1(kStrict ? nd.open2_strict : nd.open2)) & it.lanes;
      if (take != 0) add<kStrict, kDim>(t, it.node, ex, ey, ez, R2, lane_mask(take), &acc);
      const int rest = it.lanes & ~take;
      if (rest == 0) continue;
      if (nd.children == 0) {
        pairs<kDim>(t, bt, nd.begin, nd.end, rest, &acc);
      } else {
        for (int c = nd.children - 1; c >= 0; --c) stack[static_cast<std::size_t>(top++)] = Item{nd.first_child + c, rest};
      }
    }
    *sums = acc;
  }

  // Node `id` used whole by the lanes in mask m, at offsets e from its centroid (R2 = |e|^2): its field, its bound
  // err2/R^4 + err3/R^5 and its A_lo, N/(R^2 + B_2/N) >= (N - B_2/R^2)/R^2.
  template <bool kStrict, int kDim>
  HERD_WALK_TARGET static void add(const RepulsionTree& t, int id, const Lanes& ex, const Lanes& ey, const Lanes& ez,
                                   const Lanes& R2, const Lanes& m, Sums* acc) {
    using namespace lanes::HERD_WALK_NS;
    const Node& nd = t.nodes_[static_cast<std::size_t>(id)];
    // 1/R^2 and 1/R, zero in the lanes outside m (every term below then is zero there); division and root in parallel
    const Lanes full2 = set1(1.0) / R2, rinv = (sqrt(R2) * full2) & m, inv2 = full2 & m, inv3 = rinv * inv2;
    if (kDim == 3) {  // monopole and quadrupole: N e/R^3 - Q e/R^5 + (5/2)(e.Q e) e/R^7
      const auto& Q = t.quads_[static_cast<std::size_t>(id)];
      const Lanes inv5 = inv3 * inv2;
      const Lanes qx = set1(Q[0]) * ex + set1(Q[1]) * ey + set1(Q[2]) * ez;
      const Lanes qy = set1(Q[1]) * ex + set1(Q[3]) * ey + set1(Q[4]) * ez;
      const Lanes qz = set1(Q[2]) * ex + set1(Q[4]) * ey + set1(Q[5]) * ez;
      const Lanes a = set1(nd.count) * inv3 + set1(2.5) * (ex * qx + ey * qy + ez * qz) * inv5 * inv2;
      acc->fx = acc->fx + (a * ex - qx * inv5);
      acc->fy = acc->fy + (a * ey - qy * inv5);
      acc->fz = acc->fz + (a * ez - qz * inv5);
    } else {  // monopole: N e/R^3
      const Lanes s = set1(nd.count) * inv3;
      acc->fx = acc->fx + s * ex;
      acc->fy = acc->fy + s * ey;
    }
    acc->bound = acc->bound + (set1(nd.err2) + set1(kStrict ? nd.err3_strict : nd.err3) * rinv) * inv2 * inv2;
    acc->scale = acc->scale + (set1(nd.count) - set1(nd.b2sum) * inv2) * inv2;
  }

  // The pairs of the batch's lanes in `active` (bit l: lane l) with the sheep at tree positions [begin, end), a
  // sheep with itself skipped, clamped at d_min; each lane sums them in position order.
  template <int kDim>
  HERD_WALK_TARGET static void pairs(const RepulsionTree& t, const Batch& bt, int begin, int end, int active,
                                     Sums* sums) {
    using namespace lanes::HERD_WALK_NS;
    const Lanes dmin = set1(t.min_distance_), one = set1(1.0), all = lane_mask(active);
    Sums acc = *sums;
    for (int k = begin; k < end; ++k) {
      const auto u = static_cast<std::size_t>(k);
      const int self = k - bt.first;
      const Lanes use = self >= 0 && self < kWidth ? lane_mask(active & ~(1 << self)) : all;
      const Lanes ex = bt.x - set1(t.xs_[u]), ey = bt.y - set1(t.ys_[u]);
      const Lanes ez = kDim == 3 ? bt.z - set1(t.zs_[u]) : set1(0.0);
      const Lanes d = max(sqrt(kDim == 3 ? ex * ex + ey * ey + ez * ez : ex * ex + ey * ey), dmin);
      const Lanes inv = (one / (d * d * d)) & use;
      acc.fx = acc.fx + ex * inv;
      acc.fy = acc.fy + ey * inv;
      if (kDim == 3) acc.fz = acc.fz + ez * inv;
      acc.scale = acc.scale + inv * d;
    }
    *sums = acc;
  }
};
