#include "silbench/sim/physics/litchi_cluster.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "sampling.h"
#include "silbench/core/random.h"

namespace silbench::sim {
namespace {

constexpr std::uint64_t kClusterStream = 0x6c697463;  // "litc"
constexpr std::uint64_t kWindStream = 0x77696e64;     // "wind"
constexpr double kAirDamping = 0.1;  // the bodies' damping in air (Bullet's, per second)
using detail::Basis;
using detail::Cone;
using detail::Deg;
using detail::kPi;
using detail::Sampler;
using detail::Vary;

// A chain of `n` segments from `start` along `dir`, bending a little at each joint.
int AddChain(ClusterSpec* spec, int parent, StemKind kind, const Eigen::Vector3d& start,
             Eigen::Vector3d dir, double length, int n, double diameter, double bend, Sampler& s) {
  Eigen::Vector3d p = start;
  for (int i = 0; i < n; ++i) {
    if (i > 0) dir = Cone(dir, s.U(0.0, bend), s.U(-kPi, kPi));
    StemSegment seg;
    seg.parent = parent;
    seg.kind = kind;
    seg.p0_W = p;
    seg.p1_W = p + dir * (length / n);
    seg.diameter = diameter;
    p = seg.p1_W;
    spec->segments.push_back(seg);
    parent = static_cast<int>(spec->segments.size()) - 1;
  }
  return parent;
}

// The panicle's rachis: the axis goes on from the topmost fork (a chain of `forks` segments, each
// ending in a fork with one or two lateral stalks); the laterals' tips join `tips` and take
// fruits from the tips that carry the most (one each, while any carries more than one).
void AddRachis(const ClusterConfig& c, int fork, const Eigen::Vector3d& fork_p,
               const Eigen::Vector3d& fork_dir, ClusterSpec* spec, std::vector<int>* tips,
               std::vector<Eigen::Vector3d>* tip_dirs, std::vector<int>* per_tip, Sampler& s) {
  const int forks = s.I(c.rachis_forks_min, c.rachis_forks_max);
  if (forks == 0) return;
  const Eigen::Vector3d down(0, 0, -1);
  const double diameter = std::max(c.stalk_diameter, 0.75 * c.main_stem_diameter);
  const std::size_t first = spec->segments.size();
  AddChain(spec, fork, StemKind::kStalk, fork_p, (fork_dir + down).normalized(),
           s.U(c.rachis_length), forks, diameter, Deg(12.0), s);
  for (int j = 0; j < forks; ++j) {
    const int seg = static_cast<int>(first) + j;
    const StemSegment at = spec->segments[static_cast<std::size_t>(seg)];
    const Eigen::Vector3d axis = (at.p1_W - at.p0_W).normalized();
    const int laterals = s.I(1, 2);
    const double phase = s.U(-kPi, kPi);
    for (int k = 0; k < laterals; ++k) {
      const double phi = phase + kPi * k + s.U(-0.4, 0.4);
      const Eigen::Vector3d fan = Cone(axis, Deg(20.0 + s.U(c.stalk_spread_deg)), phi);
      const int tip =
          AddChain(spec, seg, StemKind::kStalk, at.p1_W, (fan + 0.5 * down).normalized(),
                   s.U(c.stalk_length), c.stalk_segments, c.stalk_diameter, Deg(10.0), s);
      const StemSegment& t = spec->segments[static_cast<std::size_t>(tip)];
      tips->push_back(tip);
      tip_dirs->push_back((t.p1_W - t.p0_W).normalized());
      const auto most = std::max_element(per_tip->begin(), per_tip->end());
      const bool share = *most > 1;
      if (share) --*most;
      per_tip->push_back(share ? 1 : 0);
    }
  }
}

}  // namespace

namespace {

// Pushes overlapping fruits apart, and out of the stems they do not hang from (the grown shape
// has no interpenetration: stems and fruits collide in the world).
void SeparateFruits(ClusterSpec* spec_ptr) {
  ClusterSpec& spec = *spec_ptr;
  for (int iter = 0; iter < 500; ++iter) {
    bool moved = false;
    for (FruitSpec& f : spec.fruits) {
      for (std::size_t g = 0; g < spec.segments.size(); ++g) {
        if (static_cast<int>(g) == f.stalk_segment) continue;
        const StemSegment& seg = spec.segments[g];
        const Eigen::Vector3d ab = seg.p1_W - seg.p0_W;
        const double t = std::clamp((f.centre_W - seg.p0_W).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const Eigen::Vector3d closest = seg.p0_W + t * ab;
        const double need = 0.5 * (f.diameter * f.axes.maxCoeff() + seg.diameter) + 1e-3;
        Eigen::Vector3d away = f.centre_W - closest;
        double dist = away.norm();
        if (dist >= need) continue;
        if (dist < 1e-9) {
          away = Eigen::Vector3d(0, 0, -1).cross(ab).normalized();
          dist = 1e-9;
        }
        f.centre_W += away / dist * (need - dist + 1e-5);
        moved = true;
      }
    }
    for (std::size_t a = 0; a < spec.fruits.size(); ++a) {
      for (std::size_t b = a + 1; b < spec.fruits.size(); ++b) {
        FruitSpec& fa = spec.fruits[a];
        FruitSpec& fb = spec.fruits[b];
        const double need =
            0.5 * (fa.diameter * fa.axes.maxCoeff() + fb.diameter * fb.axes.maxCoeff()) + 1e-3;
        Eigen::Vector3d ab = fb.centre_W - fa.centre_W;
        double dist = ab.norm();
        if (dist >= need) continue;
        if (dist < 1e-9) {
          ab = Eigen::Vector3d(1, 0, 0);
          dist = 1e-9;
        }
        const Eigen::Vector3d push = ab / dist * (0.5 * (need - dist) + 1e-5);
        fa.centre_W -= push;
        fb.centre_W += push;
        moved = true;
      }
    }
    if (!moved) break;
  }
}

}  // namespace

// Collision groups: fruits collide with each other and with the stems; stems not with stems
// (neighbours share a joint, and stalks start together at the fork); the branch with nothing.
constexpr int kFruitGroup = 2, kStemGroup = 4;

ClusterSpec GenerateCluster(const ClusterConfig& c, std::uint64_t seed) {
  Sampler s(StreamSeed(seed, kClusterStream));
  ClusterSpec spec;
  spec.anchor_W = c.anchor;
  spec.pedicel_diameter = c.pedicel_diameter;
  spec.stem_color = c.stem_color;
  spec.branch_color = c.branch_color;
  const double azimuth = Deg(s.U(c.azimuth_deg));
  const double tilt = Deg(s.U(c.main_stem_tilt_deg));
  const Eigen::Vector3d down(0, 0, -1);
  const Eigen::Vector3d dir0(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                             -std::cos(tilt));
  spec.branch_direction_W = Eigen::Vector3d(-std::sin(azimuth), std::cos(azimuth), 0.0);

  // Main stem, anchor to the topmost fork.
  const int fork = AddChain(&spec, -1, StemKind::kMainStem, c.anchor, dir0, s.U(c.main_stem_length),
                            c.main_stem_segments, c.main_stem_diameter, Deg(8.0), s);
  spec.main_segments = c.main_stem_segments;
  const Eigen::Vector3d fork_p = spec.segments[static_cast<std::size_t>(fork)].p1_W;
  const Eigen::Vector3d fork_dir =
      (fork_p - spec.segments[static_cast<std::size_t>(fork)].p0_W).normalized();

  // Primary stalks and how many fruits each carries (at least one).
  const int stalks = s.I(c.primary_stalks_min, c.primary_stalks_max);
  const int fruits = std::max(s.I(c.fruits_min, c.fruits_max), stalks);
  std::vector<int> per_stalk(static_cast<std::size_t>(stalks), 1);
  for (int i = stalks; i < fruits; ++i) ++per_stalk[static_cast<std::size_t>(s.I(0, stalks - 1))];
  const double phase = s.U(-kPi, kPi);
  std::vector<int> tips;
  std::vector<Eigen::Vector3d> tip_dirs;
  for (int i = 0; i < stalks; ++i) {
    const double phi = phase + 2.0 * kPi * i / stalks + s.U(-0.3, 0.3);
    // Stalks fan out from the fork and hang: halfway between the fan and straight down.
    const Eigen::Vector3d fan = Cone(fork_dir, Deg(s.U(c.stalk_spread_deg)), phi);
    const Eigen::Vector3d dir = (fan + 0.5 * down).normalized();
    const int tip = AddChain(&spec, fork, StemKind::kStalk, fork_p, dir, s.U(c.stalk_length),
                             c.stalk_segments, c.stalk_diameter, Deg(10.0), s);
    tips.push_back(tip);
    const StemSegment& t = spec.segments[static_cast<std::size_t>(tip)];
    tip_dirs.push_back((t.p1_W - t.p0_W).normalized());
  }

  if (c.rachis_forks_max > 0)
    AddRachis(c, fork, fork_p, fork_dir, &spec, &tips, &tip_dirs, &per_stalk, s);

  // Fruits on pedicels around each stalk tip.
  for (int i = 0; i < static_cast<int>(tips.size()); ++i) {
    const int m = per_stalk[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& tip =
        spec.segments[static_cast<std::size_t>(tips[static_cast<std::size_t>(i)])].p1_W;
    const double psi0 = s.U(-kPi, kPi);
    for (int j = 0; j < m; ++j) {
      FruitSpec f;
      f.stalk_segment = tips[static_cast<std::size_t>(i)];
      f.diameter = s.U(c.fruit_diameter);
      f.mass = s.U(c.fruit_mass);
      for (int a = 0; a < 3; ++a)
        f.axes[a] = 1.0 + s.U(-c.fruit_irregularity, c.fruit_irregularity);
      f.axes /= f.axes.mean();
      f.mature = !(c.half_mature_fraction > 0.0 && s.U(0.0, 1.0) < c.half_mature_fraction);
      f.color = Vary(f.mature ? c.fruit_color : c.half_mature_color, c.color_variation, s);
      const double cone = m == 1 ? Deg(s.U(0.0, 20.0)) : Deg(s.U(35.0, 65.0));
      const Eigen::Vector3d d = Cone(tip_dirs[static_cast<std::size_t>(i)], cone,
                                     psi0 + 2.0 * kPi * j / m + s.U(-0.2, 0.2));
      f.centre_W = tip + d * (s.U(c.pedicel_length) + 0.5 * f.diameter);
      spec.fruits.push_back(f);
    }
  }
  SeparateFruits(&spec);

  // Leaves on the branch near the anchor.
  const int leaves = s.I(c.leaves_min, c.leaves_max);
  for (int i = 0; i < leaves; ++i) {
    LeafSpec l;
    l.base_W = c.anchor + spec.branch_direction_W * s.U(-0.08, 0.08) + Eigen::Vector3d(0, 0, 0.005);
    const double a = s.U(-kPi, kPi);
    l.direction_W = Eigen::Vector3d(std::cos(a), std::sin(a), s.U(-0.9, 0.1)).normalized();
    Eigen::Vector3d e1, e2;
    Basis(l.direction_W, &e1, &e2);
    const double roll = s.U(-kPi, kPi);
    l.normal_W = (std::cos(roll) * e1 + std::sin(roll) * e2).normalized();
    l.length = s.U(c.leaf_length);
    l.width = 0.35 * l.length;
    l.color = Vary(c.leaf_color, c.color_variation, s);
    spec.leaves.push_back(l);
  }
  return spec;
}

Eigen::Vector3d PointAboveFork(const std::vector<Eigen::Vector3d>& polyline, double distance) {
  if (polyline.empty()) return Eigen::Vector3d::Zero();
  double left = distance;
  for (std::size_t i = polyline.size() - 1; i > 0; --i) {
    const Eigen::Vector3d& a = polyline[i];
    const Eigen::Vector3d& b = polyline[i - 1];
    const double len = (b - a).norm();
    if (left <= len) return a + (b - a) * (len > 0.0 ? left / len : 0.0);
    left -= len;
  }
  return polyline.front();
}

namespace {

btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d Ei(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// A frame at `p` whose z axis is `z`.
btTransform FrameAlong(const Eigen::Vector3d& p, const Eigen::Vector3d& z) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), z);
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), Bt(p));
}

void Check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("litchi cluster: " + what);
}

}  // namespace

struct ClusterWorld::Impl {
  ClusterWorldConfig config;
  ClusterSpec spec;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // branch, segments, fruits
  std::vector<std::unique_ptr<btTypedConstraint>> joints;
  btRigidBody* branch = nullptr;
  std::vector<btRigidBody*> segment_bodies;
  std::vector<btRigidBody*> fruit_bodies;
  std::vector<double> segment_lengths;
  std::mt19937_64 wind_rng;
  std::vector<Eigen::Vector3d> wind;  // current wind force per fruit
  std::int64_t steps = 0;
  double dt = 0.001;
  double breeze_force = 0.0, breeze_time = 1.0;  // Breeze(): gusts after the settling

  Impl(const ClusterWorldConfig& c, const ClusterSpec& s, std::uint64_t seed)
      : config(c), spec(s), wind_rng(StreamSeed(seed, kWindStream)) {
    Check(std::isfinite(c.physics.rate_hz) && c.physics.rate_hz >= 240.0, "physics.rate_hz");
    dt = 1.0 / c.physics.rate_hz;
    // Everything is checked before the first body enters the world (a throw after that would
    // tear the world down in the wrong order).
    for (std::size_t i = 0; i < s.segments.size(); ++i) {
      const StemSegment& seg = s.segments[i];
      const double len = (seg.p1_W - seg.p0_W).norm();
      Check(std::isfinite(len) && len > 1e-4 && seg.diameter > 0.0, "segment " + std::to_string(i));
      Check(seg.parent < static_cast<int>(i), "segment " + std::to_string(i) + " parent");
    }
    for (std::size_t i = 0; i < s.fruits.size(); ++i) {
      const FruitSpec& f = s.fruits[i];
      Check(f.diameter > 0.0 && f.mass > 0.0 && std::isfinite(f.mass) && f.stalk_segment >= 0 &&
                f.stalk_segment < static_cast<int>(s.segments.size()),
            "fruit " + std::to_string(i));
    }
    collision_config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                      solver.get(), collision_config.get());
    world->setGravity(btVector3(0, 0, -c.physics.gravity));
    btContactSolverInfo& info = world->getSolverInfo();
    info.m_numIterations = c.settle.solver_iterations;

    // The branch: static, holds the main stem.
    shapes.push_back(std::make_unique<btSphereShape>(0.5 * s.branch_diameter));
    branch = AddBody(shapes.back().get(), 0.0,
                     btTransform(btQuaternion::getIdentity(), Bt(s.anchor_W)), 0, 0);
    const double density = c.cluster.wood_density;
    const double d_ref = c.cluster.main_stem_diameter;
    for (std::size_t i = 0; i < s.segments.size(); ++i) {
      const StemSegment& seg = s.segments[i];
      const Eigen::Vector3d axis = seg.p1_W - seg.p0_W;
      const double len = axis.norm();
      const double r = 0.5 * seg.diameter;
      shapes.push_back(std::make_unique<btCylinderShapeZ>(btVector3(r, r, 0.5 * len)));
      const double mass = density * kPi * r * r * len;
      btRigidBody* b =
          AddBody(shapes.back().get(), mass, FrameAlong(0.5 * (seg.p0_W + seg.p1_W), axis / len),
                  kStemGroup, kFruitGroup);
      RaiseInertia(b, seg.diameter / d_ref);
      segment_bodies.push_back(b);
      segment_lengths.push_back(len);
      btRigidBody* parent =
          seg.parent < 0 ? branch : segment_bodies[static_cast<std::size_t>(seg.parent)];
      AddJoint(parent, b, seg.p0_W, seg.diameter / d_ref);
    }
    for (std::size_t i = 0; i < s.fruits.size(); ++i) {
      const FruitSpec& f = s.fruits[i];
      shapes.push_back(std::make_unique<btSphereShape>(0.5 * f.diameter));
      btRigidBody* b = AddBody(shapes.back().get(), f.mass,
                               btTransform(btQuaternion::getIdentity(), Bt(f.centre_W)),
                               kFruitGroup, kFruitGroup | kStemGroup);
      b->setRollingFriction(0.01);
      fruit_bodies.push_back(b);
      const Eigen::Vector3d top = s.segments[static_cast<std::size_t>(f.stalk_segment)].p1_W;
      AddJoint(segment_bodies[static_cast<std::size_t>(f.stalk_segment)], b, top,
               c.cluster.pedicel_diameter / d_ref);
    }
    wind.assign(s.fruits.size(), Eigen::Vector3d::Zero());
  }

  // A thin stem segment's own rotational inertia (~1e-8 kg m^2) is far too small for its joint
  // springs at the fixed step: raise it to a floor that keeps the spring and damper stable
  // (k dt^2 / I and c dt / I well below 1). The hanging equilibrium (the droop) depends only on
  // masses and stiffness, and the cluster's swing on the fruits' inertia (~1e-3 kg m^2), so
  // neither changes noticeably; only the stem's own fast wobble is slowed.
  void RaiseInertia(btRigidBody* b, double thickness) {
    const double scale = std::pow(thickness, 4.0);
    const double k = config.cluster.joint_stiffness * scale;
    const double c = config.cluster.joint_damping * scale;
    const double floor = std::max(20.0 * k * dt * dt, 4.0 * c * dt);
    const btVector3 inv = b->getInvInertiaDiagLocal();
    btVector3 I(0, 0, 0);
    for (int i = 0; i < 3; ++i) I[i] = std::max(inv[i] > 0 ? 1.0 / inv[i] : 0.0, floor);
    b->setMassProps(1.0 / b->getInvMass(), I);
    b->updateInertiaTensor();
  }

  btRigidBody* AddBody(btCollisionShape* shape, double mass, const btTransform& X, int group,
                       int mask) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0.0 && shape) shape->calculateLocalInertia(mass, inertia);
    motion_states.push_back(std::make_unique<btDefaultMotionState>(X));
    btRigidBody::btRigidBodyConstructionInfo ci(mass, motion_states.back().get(), shape, inertia);
    ci.m_friction = 0.5;
    ci.m_linearDamping =
        kAirDamping;  // air, and what the contacts between fruits need to calm down
    ci.m_angularDamping = ci.m_linearDamping;
    bodies.push_back(std::make_unique<btRigidBody>(ci));
    btRigidBody* b = bodies.back().get();
    if (mass > 0.0) b->setActivationState(DISABLE_DEACTIVATION);
    if (group == 0) {
      b->setCollisionFlags(b->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
      world->addRigidBody(b, 0, 0);
    } else {
      world->addRigidBody(b, group, mask);
    }
    return b;
  }

  // An angular spring-damper at `p` whose rest pose is the current (grown) one; translation
  // locked. `thickness` = d / d_main scales the stiffness and damping by thickness^4.
  void AddJoint(btRigidBody* a, btRigidBody* b, const Eigen::Vector3d& p, double thickness) {
    const btTransform J(btQuaternion::getIdentity(), Bt(p));
    const btTransform in_a = a->getCenterOfMassTransform().inverse() * J;
    const btTransform in_b = b->getCenterOfMassTransform().inverse() * J;
    auto joint = std::make_unique<btGeneric6DofSpring2Constraint>(*a, *b, in_a, in_b);
    joint->setLinearLowerLimit(btVector3(0, 0, 0));
    joint->setLinearUpperLimit(btVector3(0, 0, 0));
    joint->setAngularLowerLimit(btVector3(1, 1, 1));  // lower > upper: free, the spring holds it
    joint->setAngularUpperLimit(btVector3(-1, -1, -1));
    const double scale = std::pow(thickness, 4.0);
    for (int i = 3; i < 6; ++i) {
      joint->enableSpring(i, true);
      joint->setStiffness(i, config.cluster.joint_stiffness * scale, false);
      joint->setDamping(i, config.cluster.joint_damping * scale, false);
    }
    joint->setEquilibriumPoint();
    world->addConstraint(joint.get(), true);
    joints.push_back(std::move(joint));
  }

  void Step() {
    const SettleConfig& sc = config.settle;
    const double t = steps * dt;
    const bool settling_wind = sc.wind_force > 0.0 && t < sc.wind_until;
    if (settling_wind || breeze_force > 0.0) {
      // Ornstein-Uhlenbeck gusts per fruit, horizontal.
      std::normal_distribution<double> n01(0.0, 1.0);
      const double force = settling_wind ? sc.wind_force : breeze_force;
      const double a = std::exp(-dt / (settling_wind ? sc.wind_time : breeze_time));
      const double b = force * std::sqrt(1.0 - a * a);
      for (std::size_t i = 0; i < wind.size(); ++i) {
        const double wx = n01(wind_rng), wy = n01(wind_rng);
        wind[i] = a * wind[i] + b * Eigen::Vector3d(wx, wy, 0.0);
        fruit_bodies[i]->applyCentralForce(Bt(wind[i]));
      }
    }
    world->stepSimulation(dt, 0, dt);
    ++steps;
  }

  double KineticEnergy() const {
    double e = 0.0;
    for (const auto& b : bodies) {
      if (b->getInvMass() == 0.0) continue;
      const double m = 1.0 / b->getInvMass();
      const btVector3 v = b->getLinearVelocity();
      const btVector3 w = b->getAngularVelocity();
      const btVector3 Iw = b->getInvInertiaTensorWorld().inverse() * w;
      e += 0.5 * m * v.length2() + 0.5 * w.dot(Iw);
    }
    return e;
  }

  SimTime Time() const { return SecondsToSimTime(steps * dt); }
  SimTime StepTime() const { return SecondsToSimTime(dt); }
};

ClusterWorld::ClusterWorld(const ClusterWorldConfig& config, const ClusterSpec& spec,
                           std::uint64_t seed)
    : impl_(std::make_unique<Impl>(config, spec, seed)) {}
ClusterWorld::~ClusterWorld() {
  if (!impl_) return;
  for (auto& j : impl_->joints) impl_->world->removeConstraint(j.get());
  for (auto& b : impl_->bodies) impl_->world->removeRigidBody(b.get());
}

void ClusterWorld::Breeze(double force_std, double time_s) {
  if (!(std::isfinite(force_std) && force_std >= 0.0 && std::isfinite(time_s) && time_s > 0.0)) {
    throw std::invalid_argument("ClusterWorld::Breeze: force >= 0 N and time > 0 s");
  }
  impl_->breeze_force = force_std;
  impl_->breeze_time = time_s;
  if (force_std <= 0.0) return;
  for (const auto& b : impl_->bodies)
    if (b->getInvMass() > 0.0) b->setDamping(kAirDamping, kAirDamping);
  impl_->world->getSolverInfo().m_numIterations = impl_->config.settle.breeze_iterations;
}

void ClusterWorld::Step() { impl_->Step(); }
void ClusterWorld::StepTo(SimTime t) {
  while (impl_->Time() < t) impl_->Step();
}
SimTime ClusterWorld::time() const { return impl_->Time(); }
double ClusterWorld::KineticEnergy() const { return impl_->KineticEnergy(); }
const ClusterSpec& ClusterWorld::spec() const { return impl_->spec; }

SettleResult ClusterWorld::Settle() {
  const SettleConfig& sc = impl_->config.settle;
  const SimTime limit = SecondsToSimTime(sc.max_time);
  const SimTime hold = SecondsToSimTime(sc.hold_time);
  const SimTime calm_from = SecondsToSimTime(sc.wind_force > 0.0 ? sc.wind_until : 0.0);
  // The mean over the last hold_time: the contacts of fruits resting on each other pop now and
  // then (single steps of a few uJ in a cluster that no longer moves), which a test of every
  // step against the threshold took for motion (8 of 200 clusters never settled).
  const std::size_t window =
      static_cast<std::size_t>(std::max<SimTime>(1, hold / impl_->StepTime()));
  std::vector<double> recent(window, 0.0);
  double sum = 0.0;
  std::size_t filled = 0, next = 0;
  bool relaxing = false;
  // Coarse while the cluster still swings, then the full iterations for the final hold: the
  // pose it settles in is the full solver's (the hold window starts again at the switch).
  btContactSolverInfo& solver = impl_->world->getSolverInfo();
  bool fine = sc.coarse_iterations <= 0 || sc.coarse_iterations >= sc.solver_iterations;
  if (!fine) solver.m_numIterations = sc.coarse_iterations;
  while (impl_->Time() < limit) {
    impl_->Step();
    const SimTime t = impl_->Time();
    const double e = impl_->KineticEnergy();
    if (t <= calm_from) continue;
    if (!relaxing) {
      for (const auto& b : impl_->bodies)
        if (b->getInvMass() > 0.0) b->setDamping(sc.damping, sc.damping);
      relaxing = true;
    }
    sum += e - recent[next];
    recent[next] = e;
    next = (next + 1) % window;
    filled = std::min(window, filled + 1);
    if (filled < window) continue;
    const double mean = sum / static_cast<double>(window);
    if (!fine && mean < sc.refine_energy) {
      fine = true;
      solver.m_numIterations = sc.solver_iterations;
      std::fill(recent.begin(), recent.end(), 0.0);
      sum = 0.0;
      filled = next = 0;
    } else if (fine && mean < sc.kinetic_energy) {
      return {true, t, e};
    }
  }
  return {false, impl_->Time(), impl_->KineticEnergy()};
}

ClusterSnapshot ClusterWorld::Snapshot() const {
  ClusterSnapshot s;
  s.t = impl_->Time();
  for (std::size_t i = 0; i < impl_->segment_bodies.size(); ++i) {
    const btTransform X = impl_->segment_bodies[i]->getCenterOfMassTransform();
    const double h = 0.5 * impl_->segment_lengths[i];
    s.segments.emplace_back(Ei(X * btVector3(0, 0, -h)), Ei(X * btVector3(0, 0, h)));
  }
  for (std::size_t i = 0; i < impl_->fruit_bodies.size(); ++i) {
    const btTransform X = impl_->fruit_bodies[i]->getCenterOfMassTransform();
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    const btQuaternion q = X.getRotation();
    iso.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
    iso.translation() = Ei(X.getOrigin());
    s.fruits.push_back(iso);
    s.pedicel_tops.push_back(
        s.segments[static_cast<std::size_t>(impl_->spec.fruits[i].stalk_segment)].second);
  }
  return s;
}

ClusterTruth ClusterWorld::Truth() const {
  const ClusterSnapshot s = Snapshot();
  ClusterTruth t;
  t.main_stem.push_back(s.segments.front().first);
  for (int i = 0; i < impl_->spec.main_segments; ++i)
    t.main_stem.push_back(s.segments[static_cast<std::size_t>(i)].second);
  t.fork_W = t.main_stem.back();
  t.picking_point_W = PointAboveFork(t.main_stem, impl_->config.cluster.picking_offset);
  for (std::size_t i = 0; i < s.fruits.size(); ++i) {
    t.fruit_centres.push_back(s.fruits[i].translation());
    t.fruit_radii.push_back(0.5 * impl_->spec.fruits[i].diameter);
  }
  return t;
}

}  // namespace silbench::sim
