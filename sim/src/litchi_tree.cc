#include "litchi_tree.h"

#include <algorithm>
#include <cmath>

namespace silbench::sim {
namespace {

using detail::Basis;
using detail::Cone;
using detail::Deg;
using detail::kPi;
using detail::Sampler;
using detail::Vary;

// How far p lies inside the crown's dome: 0 at its centre, 1 on its surface.
double InDome(const TreeShape& t, const Eigen::Vector3d& p) {
  return (p - t.crown_centre).cwiseQuotient(t.crown_radii).norm();
}

// The direction from the crown's centre through p (outward), flattened a little towards the
// horizontal so that the crown spreads rather than climbs.
Eigen::Vector3d Outward(const TreeShape& t, const Eigen::Vector3d& p) {
  Eigen::Vector3d d = (p - t.crown_centre).cwiseQuotient(t.crown_radii);
  if (d.norm() < 1e-6) d = Eigen::Vector3d::UnitZ();
  return d.normalized();
}

struct Grower {
  const OrchardConfig& o;
  const ClusterConfig& c;
  const TreeShape& t;
  Sampler& s;
  std::vector<WoodSpec>* wood;
  std::vector<LeafSpec>* leaflets;
  std::vector<WoodSpec> attach;  // branch pieces a bearing shoot may start from

  // One branch of `order` (0 scaffold, 1 lateral, 2 twig) from p along dir: pieces of `step`
  // whose diameter falls from d0 to d1, bending at random and towards `tropism`, ending when it
  // leaves the crown (or at `length`); laterals (or twigs) start along it.
  void Branch(Eigen::Vector3d p, Eigen::Vector3d dir, double length, double d0, double d1,
              int order) {
    const double step = order == 0 ? 0.2 : (order == 1 ? 0.08 : 0.05);
    const int n = std::max(2, static_cast<int>(std::ceil(length / step)));
    const double bend = order == 0 ? 0.10 : 0.18;
    for (int i = 0; i < n; ++i) {
      const double f = (i + 0.5) / n;
      const double d = d0 + (d1 - d0) * f;
      const Eigen::Vector3d pull = order == 0 ? Eigen::Vector3d(0, 0, 0.12) : 0.25 * Outward(t, p);
      dir = (dir + pull + Cone(dir, bend, s.U(-kPi, kPi)) - dir).normalized();
      const Eigen::Vector3d q = p + dir * (length / n);
      wood->push_back({p, q, d});
      if (order >= 1) attach.push_back(wood->back());
      p = q;
      if (InDome(t, p) > 1.0) break;
      if (order < 2 && i >= 1 && s.U(0.0, 1.0) < (order == 0 ? 0.9 : 0.85)) {
        // A side branch, turned 35-70 deg off this one towards the outside of the crown.
        const Eigen::Vector3d side =
            (Cone(dir, Deg(s.U(35.0, 70.0)), s.U(-kPi, kPi)) + 0.6 * Outward(t, p)).normalized();
        const double rest = (1.0 - f) * length;
        if (order == 0) {
          Branch(p, side, std::max(0.3, s.U(0.5, 0.9) * rest + 0.4), 0.6 * d, 0.012, 1);
        } else if (s.U(0.0, 1.0) < t.twig_fraction) {
          Twig(p, side);
        }
      }
    }
    if (order >= 1 && s.U(0.0, 1.0) < t.twig_fraction) Rosette(p, dir);
  }

  // A twig: a few short pieces ending in a rosette of compound leaves.
  void Twig(const Eigen::Vector3d& p, const Eigen::Vector3d& dir) {
    Branch(p, dir, s.U(0.10, 0.25), 0.009, 0.005, 2);
  }

  // Compound leaves at a twig's tip, fanned around its direction and outwards; only in the
  // crown's outer shell (a litchi crown's inside is shaded and bare).
  void Rosette(const Eigen::Vector3d& tip, const Eigen::Vector3d& dir) {
    if (InDome(t, tip) < 0.6) return;
    const int leaves = s.I(4, 6);
    const Eigen::Vector3d out = (dir + Outward(t, tip)).normalized();
    for (int k = 0; k < leaves; ++k) {
      const Eigen::Vector3d d =
          (Cone(out, Deg(s.U(20.0, 70.0)), 2.0 * kPi * (k + s.U(0.0, 0.6)) / leaves) +
           Eigen::Vector3d(0, 0, -0.25))
              .normalized();
      Leaf(tip, d);
    }
  }

  // A compound leaf with its rachis drawn (a background tree's leaves without: too thin to see).
  void Leaf(const Eigen::Vector3d& base, const Eigen::Vector3d& dir) {
    const std::size_t first = leaflets->size();
    AddCompoundLeaf(o, c, base, dir, s, leaflets, t.leaf_scale);
    if (t.leaf_scale != 1.0 || leaflets->size() == first) return;
    wood->push_back({base, leaflets->back().base_W, 0.0025});
  }

  // Twigs out to the crown's shell: `n` points drawn on its outer tenth (above the trunk's
  // height), each reached by a twig from the nearest branch piece and holding a rosette. This is
  // what closes the crown: a litchi tree carries its leaves in an outer layer.
  void Shell(int n, double min_z) {
    if (attach.empty()) return;
    for (int k = 0; k < n; ++k) {
      const double az = s.U(-kPi, kPi), el = std::asin(s.U(-0.4, 1.0));
      const Eigen::Vector3d unit(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                 std::sin(el));
      const Eigen::Vector3d q = t.crown_centre + s.U(0.88, 1.0) * unit.cwiseProduct(t.crown_radii);
      if (q.z() < min_z) continue;
      const WoodSpec* near = &attach.front();
      for (const WoodSpec& w : attach)
        if ((w.p1_W - q).squaredNorm() < (near->p1_W - q).squaredNorm()) near = &w;
      const Eigen::Vector3d from = near->p1_W;
      const double reach = (q - from).norm();
      if (reach > 0.6) continue;  // too far from any branch: leave the gap
      const int pieces = std::max(1, static_cast<int>(std::ceil(reach / 0.08)));
      Eigen::Vector3d p = from;
      for (int i = 0; i < pieces; ++i) {
        const Eigen::Vector3d next =
            from + (q - from) * (i + 1.0) / pieces +
            Eigen::Vector3d(0, 0, 0.03 * std::sin(kPi * (i + 1.0) / pieces));
        wood->push_back({p, next, 0.007 - 0.002 * (i + 0.5) / pieces});
        p = next;
      }
      Rosette(q, (q - from).normalized());
    }
  }

  // A bearing shoot from the branch piece nearest the anchor to the anchor: three pieces,
  // compound leaves at its end above the panicle.
  void Shoot(const Eigen::Vector3d& anchor) {
    if (attach.empty()) return;
    Eigen::Vector3d from = attach.front().p1_W;
    double best = 1e30;
    for (const WoodSpec& w : attach) {
      // Behind or beside the anchor (never in front of it, which would cross the view), above.
      const Eigen::Vector3d q = w.p1_W;
      if (q.y() < anchor.y() - 0.05) continue;
      const double dist = (q - anchor).norm() + 0.5 * std::max(0.0, anchor.z() - q.z());
      if (dist < best) {
        best = dist;
        from = q;
      }
    }
    const Eigen::Vector3d mid = 0.5 * (from + anchor) + Eigen::Vector3d(0, 0, 0.06);
    const Eigen::Vector3d pts[4] = {from, 0.5 * (from + mid), mid, anchor};
    for (int i = 0; i < 3; ++i) wood->push_back({pts[i], pts[i + 1], 0.009 - 0.001 * i});
    const Eigen::Vector3d along = (anchor - mid).normalized();
    for (int k = 0; k < s.I(2, 3); ++k) {
      const Eigen::Vector3d d =
          (Cone(along, Deg(s.U(40.0, 80.0)), s.U(-kPi, kPi)) + Eigen::Vector3d(0, -0.3, 0.1))
              .normalized();
      Leaf(anchor, d);
    }
  }
};

}  // namespace

TreeShape OrchardTreeShape(const OrchardConfig& o) {
  TreeShape t;
  const double front = o.crown_centre.y() - 0.5 * o.crown_depth;
  t.crown_radii = Eigen::Vector3d(0.6 * o.crown_width + 0.2, 1.0, 0.5 * o.crown_height + 0.7);
  // The dome's front 0.15 m before the crown face: the clusters hang inside its outer leaves.
  t.crown_centre = Eigen::Vector3d(o.crown_centre.x(), front - 0.15 + t.crown_radii.y(),
                                   o.crown_centre.z() + 0.1);
  t.foot = Eigen::Vector3d(t.crown_centre.x(), t.crown_centre.y(), 0.0);
  t.trunk_diameter = o.trunk_diameter;
  return t;
}

void GrowLitchiTree(const OrchardConfig& o, const ClusterConfig& c, const TreeShape& t,
                    const std::vector<Eigen::Vector3d>& anchors, Sampler& s,
                    std::vector<WoodSpec>* wood, std::vector<LeafSpec>* leaflets) {
  Grower g{o, c, t, s, wood, leaflets, {}};
  // A short trunk, leaning a little, tapering to where the scaffolds part.
  const double trunk_h = std::max(0.3, t.crown_centre.z() - t.crown_radii.z() + s.U(0.0, 0.3));
  Eigen::Vector3d p = t.foot;
  const Eigen::Vector3d lean(s.U(-0.06, 0.06), s.U(-0.06, 0.06), 1.0);
  const int pieces = std::max(2, static_cast<int>(std::ceil(trunk_h / 0.12)));
  for (int i = 0; i < pieces; ++i) {
    const Eigen::Vector3d q = p + lean.normalized() * (trunk_h / pieces);
    wood->push_back({p, q, t.trunk_diameter * (1.0 - 0.3 * (i + 0.5) / pieces)});
    p = q;
  }
  const int scaffolds = s.I(3, 5);
  const double az0 = s.U(-kPi, kPi);
  for (int k = 0; k < scaffolds; ++k) {
    const double az = az0 + 2.0 * kPi * (k + s.U(-0.2, 0.2)) / scaffolds;
    const double el = Deg(s.U(35.0, 60.0));  // above the horizontal
    const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
    g.Branch(p, dir, s.U(1.3, 2.2), 0.55 * t.trunk_diameter, 0.02, 0);
  }
  // The shell's twigs: about 50 per square metre of the dome's surface (fewer on a background
  // tree), then the bearing shoots.
  const Eigen::Vector3d& r = t.crown_radii;
  const double area = 4.0 * kPi *
                      std::pow((std::pow(r.x() * r.y(), 1.6) + std::pow(r.x() * r.z(), 1.6) +
                                std::pow(r.y() * r.z(), 1.6)) /
                                   3.0,
                               1.0 / 1.6);
  g.Shell(static_cast<int>(std::lround(12.0 * area * t.twig_fraction)), p.z());
  for (const Eigen::Vector3d& a : anchors) g.Shoot(a);
}

void AddCompoundLeaf(const OrchardConfig& o, const ClusterConfig& c, const Eigen::Vector3d& base,
                     const Eigen::Vector3d& dir, Sampler& s, std::vector<LeafSpec>* out,
                     double scale) {
  const int pairs = s.I(o.leaflet_pairs_min, o.leaflet_pairs_max);
  const double length = s.U(o.leaflet_length) * scale;
  Eigen::Vector3d e1, e2;
  Basis(dir, &e1, &e2);
  const double roll = s.U(-kPi, kPi);
  const Eigen::Vector3d face = (std::cos(roll) * e1 + std::sin(roll) * e2).normalized();
  const Eigen::Vector3d side = face.cross(dir).normalized();
  const Eigen::Vector3d color = Vary(c.leaf_color, c.color_variation, s);
  for (int k = 0; k < pairs; ++k) {
    const Eigen::Vector3d at = base + dir * (0.35 * length * (k + 0.6));
    for (int sign = -1; sign <= 1; sign += 2) {
      LeafSpec l;
      l.base_W = at;
      const double a = Deg(s.U(40.0, 60.0));
      l.direction_W = (std::cos(a) * dir + sign * std::sin(a) * side).normalized();
      l.normal_W = Cone(face, Deg(s.U(0.0, 25.0)), s.U(-kPi, kPi));
      l.normal_W = (l.normal_W - l.normal_W.dot(l.direction_W) * l.direction_W).normalized();
      l.length = length * s.U(0.8, 1.1);
      l.width = 0.33 * l.length;
      l.color = color;
      out->push_back(l);
    }
  }
}

}  // namespace silbench::sim
