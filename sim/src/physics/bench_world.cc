#include "silbench/sim/physics/bench_world.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <random>

#include "segment_distance.h"
#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/core/units.h"

namespace silbench::sim {
namespace {

constexpr int kGroupStatic = 1;
constexpr int kGroupTarget = 2;

// Surface motion of a belt, reached through the belt's collision-object user pointer so that
// worlds in parallel threads stay independent (gContactAddedCallback is process-wide).
struct BeltSurface {
  btVector3 direction{1, 0, 0};
  btScalar speed = 0;
};

// Makes the solver drive the relative tangential velocity at a belt contact to the belt speed
// (Bullet's contact "surface motion"; honoured with SOLVER_ENABLE_FRICTION_DIRECTION_CACHING).
void ApplyBeltMotion(btManifoldPoint& cp, const btCollisionObject* body0,
                     const btCollisionObject* body1) {
  const bool belt_is_0 =
      body0->getCollisionFlags() & btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK;
  const btCollisionObject* belt_obj = belt_is_0 ? body0 : body1;
  const auto* belt = static_cast<const BeltSurface*>(belt_obj->getUserPointer());
  if (belt == nullptr) return;
  const btVector3 n = cp.m_normalWorldOnB;
  btVector3 dir1 = belt->direction - n * n.dot(belt->direction);
  if (dir1.length2() < 1e-12) return;
  dir1.normalize();
  cp.m_lateralFrictionDir1 = dir1;
  cp.m_lateralFrictionDir2 = n.cross(dir1).normalized();
  // The solver drives dir . (v_A - v_B) to m_contactMotion1; the belt body itself is static.
  cp.m_contactMotion1 = belt_is_0 ? -belt->speed : belt->speed;
  cp.m_contactMotion2 = 0;
  cp.m_contactPointFlags |= BT_CONTACT_FLAG_LATERAL_FRICTION_INITIALIZED;
}

bool BeltContactAdded(btManifoldPoint& cp, const btCollisionObjectWrapper* w0, int, int,
                      const btCollisionObjectWrapper* w1, int, int) {
  ApplyBeltMotion(cp, w0->getCollisionObject(), w1->getCollisionObject());
  return false;
}

void InstallContactCallback() {
  static std::once_flag once;
  std::call_once(once, [] { gContactAddedCallback = &BeltContactAdded; });
}

Eigen::Isometry3d ToEigen(const btTransform& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = b[r][c];
  X.translation() = Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z());
  return X;
}

struct ActiveTarget {
  int id = 0;
  TargetSpec spec;
  std::unique_ptr<btCylinderShapeZ> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  double prev_x = 0.0;  // centre x at the previous step
};

struct BeamChannel {
  Eigen::Vector3d from;
  Eigen::Vector3d to;
  bool blocked = false;        // ray state at the last step
  bool output = false;         // debounced state
  SimTime pending_since = -1;  // raw time of an unconfirmed change, -1 if none
  double prev_clearance = std::numeric_limits<double>::infinity();
  SimTime last_output = std::numeric_limits<SimTime>::min();
};

}  // namespace

struct BenchWorld::Impl {
  const BenchWorldConfig config;  // copied: the world owns an immutable copy
  std::vector<TargetSpec> schedule;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;

  BeltSurface belt_surface;
  std::unique_ptr<btStaticPlaneShape> belt_shape;
  std::unique_ptr<btRigidBody> belt_body;

  std::vector<ActiveTarget> active;  // ascending id
  std::vector<TargetTruth> truth;
  std::size_t next_spawn = 0;

  std::vector<BeamChannel> channels;
  std::vector<BeamEdge> beam_edges;
  mutable std::vector<LaserEdge> laser_edges;
  mutable bool laser_dirty = true;
  std::mt19937_64 jitter_rng;
  double ripple_phase = 0.0;

  std::int64_t steps = 0;
  SimTime now = 0;
  double belt_position = 0.0;
  double belt_speed = 0.0;
  std::deque<std::pair<SimTime, std::int64_t>> encoder_history;

  Impl(const BenchWorldConfig& c, std::uint64_t seed)
      : config(c),
        schedule(ResolveTargets(c, seed)),
        jitter_rng(StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kBeamJitter))) {
    std::mt19937_64 ripple_rng(
        StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kBeltRipple)));
    ripple_phase = std::uniform_real_distribution<double>(0.0, 2.0 * kPi)(ripple_rng);
    InstallContactCallback();
    collision_config = std::make_unique<btDefaultCollisionConfiguration>();
    // A full contact manifold from the first frame keeps a tube standing on its flat end steady.
    collision_config->setConvexConvexMultipointIterations(4, 4);
    collision_config->setPlaneConvexMultipointIterations(4, 4);
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                      solver.get(), collision_config.get());
    world->getDispatchInfo().m_deterministicOverlappingPairs = true;
    world->getSolverInfo().m_solverMode |=
        SOLVER_ENABLE_FRICTION_DIRECTION_CACHING | SOLVER_USE_2_FRICTION_DIRECTIONS;
    world->setGravity(btVector3(0, 0, static_cast<btScalar>(-c.physics.gravity)));

    const BeltConfig& b = c.belt;
    // The belt surface is a static plane at top_z: Bullet's box-cylinder contact glitches when a
    // tube passes over the box centre, the plane-convex contact does not. Tubes are retired at
    // the belt's ends and sides, so the plane never carries anything beyond the belt.
    belt_shape =
        std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), static_cast<btScalar>(b.top_z));
    btRigidBody::btRigidBodyConstructionInfo belt_info(0, nullptr, belt_shape.get());
    belt_info.m_startWorldTransform.setIdentity();
    belt_info.m_friction = static_cast<btScalar>(b.friction);
    belt_info.m_restitution = static_cast<btScalar>(b.restitution);
    belt_body = std::make_unique<btRigidBody>(belt_info);
    belt_body->setCollisionFlags(belt_body->getCollisionFlags() |
                                 btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
    belt_body->setUserPointer(&belt_surface);
    world->addRigidBody(belt_body.get(), kGroupStatic, kGroupTarget);

    truth.resize(schedule.size());
    for (std::size_t i = 0; i < schedule.size(); ++i) {
      truth[i].id = static_cast<int>(i) + 1;
      truth[i].diameter = schedule[i].diameter;
      truth[i].height = schedule[i].height;
    }
    const BeamSensorConfig& s = c.beam_sensor;
    for (const BeamConfig& beam : s.beams) {
      BeamChannel ch;
      const double x = s.x + beam.dx;
      const double z = b.top_z + beam.z;
      ch.from = Eigen::Vector3d(x, -0.5 * b.width - s.overhang, z);
      ch.to = Eigen::Vector3d(x, 0.5 * b.width + s.overhang, z);
      channels.push_back(ch);
    }
    encoder_history.emplace_back(0, 0);
    SpawnDue();
    for (BeamChannel& ch : channels) ch.prev_clearance = Clearance(ch);
  }

  ~Impl() {
    for (ActiveTarget& t : active) world->removeRigidBody(t.body.get());
    world->removeRigidBody(belt_body.get());
  }

  double SpeedAt(SimTime t) const {
    const BeltConfig& b = config.belt;
    const double ts = SimTimeToSeconds(t);
    double ramp = 1.0;
    if (b.ramp_time > 0.0) {
      const double s = std::clamp(ts / b.ramp_time, 0.0, 1.0);
      ramp = s * s * (3.0 - 2.0 * s);
    }
    const double ripple =
        b.ripple_amplitude * std::sin(2.0 * kPi * b.ripple_frequency * ts + ripple_phase);
    return std::max(0.0, ramp * (b.speed + ripple));
  }

  double SpawnX(const TargetSpec& s) const {
    return -0.5 * config.belt.length + 0.5 * s.diameter + 0.02;
  }
  double ExitX(const TargetSpec& s) const {
    return 0.5 * config.belt.length - 0.5 * s.diameter - 0.02;
  }

  // Places every scheduled tube whose belt coordinate has reached the upstream end. A tube that
  // enters while the belt moves already moves with it (it rode the belt upstream of the modelled
  // section), so it is not jolted.
  void SpawnDue() {
    while (next_spawn < schedule.size()) {
      const TargetSpec& s = schedule[next_spawn];
      const double x = s.x + belt_position;
      if (x < SpawnX(s)) break;
      const int id = static_cast<int>(next_spawn) + 1;
      TargetTruth& gt = truth[next_spawn];
      ++next_spawn;
      gt.spawn_time = now;
      if (x > ExitX(s)) {  // already past the modelled section
        gt.fate = TargetFate::kExited;
        gt.retire_time = now;
        continue;
      }
      ActiveTarget t;
      t.id = id;
      t.spec = s;
      const double r = 0.5 * s.diameter;
      t.shape = std::make_unique<btCylinderShapeZ>(btVector3(r, r, 0.5 * s.height));
      btVector3 inertia(0, 0, 0);
      t.shape->calculateLocalInertia(static_cast<btScalar>(s.mass), inertia);
      btTransform start;
      start.setIdentity();
      start.setOrigin(btVector3(x, s.y, config.belt.top_z + 0.5 * s.height + 1e-4));
      t.motion = std::make_unique<btDefaultMotionState>(start);
      btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(s.mass), t.motion.get(),
                                                    t.shape.get(), inertia);
      info.m_friction = static_cast<btScalar>(config.targets.friction);
      info.m_restitution = 0;
      t.body = std::make_unique<btRigidBody>(info);
      t.body->setActivationState(DISABLE_DEACTIVATION);
      t.body->setLinearVelocity(btVector3(static_cast<btScalar>(belt_speed), 0, 0));
      world->addRigidBody(t.body.get(), kGroupTarget, kGroupStatic | kGroupTarget);
      t.prev_x = x;
      gt.fate = TargetFate::kOnBelt;
      active.push_back(std::move(t));
    }
  }

  void RefreshPersistentContacts() {
    const int n = dispatcher->getNumManifolds();
    for (int i = 0; i < n; ++i) {
      btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
      const btCollisionObject* b0 = m->getBody0();
      const btCollisionObject* b1 = m->getBody1();
      if (b0 != belt_body.get() && b1 != belt_body.get()) continue;
      for (int k = 0; k < m->getNumContacts(); ++k) ApplyBeltMotion(m->getContactPoint(k), b0, b1);
    }
  }

  // Signed clearance of a beam: distance from the beam segment to the nearest tube surface
  // (negative inside). Used to place edges between physics steps.
  double Clearance(const BeamChannel& ch) const {
    double best = std::numeric_limits<double>::infinity();
    for (const ActiveTarget& t : active) {
      const btTransform& X = t.body->getWorldTransform();
      const btVector3 c = X.getOrigin();
      const btVector3 axis = X.getBasis().getColumn(2) * static_cast<btScalar>(0.5 * t.spec.height);
      const Eigen::Vector3d a0(c.x() - axis.x(), c.y() - axis.y(), c.z() - axis.z());
      const Eigen::Vector3d a1(c.x() + axis.x(), c.y() + axis.y(), c.z() + axis.z());
      const double d =
          internal::SegmentSegmentDistance(ch.from, ch.to, a0, a1) - 0.5 * t.spec.diameter;
      best = std::min(best, d);
    }
    return best;
  }

  // The beam as a ray test against the exact tube geometry at the current Bullet poses.
  // (Bullet's own convex ray casts were measured 3 mm off near tangency, both the default
  // sub-simplex cast (early) and the GJK cast (late): too coarse for a 20 mm-spaced beam pair.)
  bool RayBlocked(const BeamChannel& ch) const {
    for (const ActiveTarget& t : active) {
      const btTransform& X = t.body->getWorldTransform();
      const btVector3 c = X.getOrigin();
      const btVector3 axis = X.getBasis().getColumn(2);
      if (internal::SegmentHitsCylinder(ch.from, ch.to, Eigen::Vector3d(c.x(), c.y(), c.z()),
                                        Eigen::Vector3d(axis.x(), axis.y(), axis.z()),
                                        0.5 * t.spec.diameter, 0.5 * t.spec.height)) {
        return true;
      }
    }
    return false;
  }

  SimTime Interpolate(SimTime t0, SimTime t1, double f0, double f1) const {
    if (!std::isfinite(f0) || !std::isfinite(f1) || (f0 > 0) == (f1 > 0) || f0 == f1) return t1;
    const double a = std::clamp(f0 / (f0 - f1), 0.0, 1.0);
    return t0 + static_cast<SimTime>(std::llround(a * static_cast<double>(t1 - t0)));
  }

  void SampleBeams(SimTime t_prev) {
    const BeamSensorConfig& s = config.beam_sensor;
    std::uniform_real_distribution<double> jitter(-0.5 * s.jitter_ms, 0.5 * s.jitter_ms);
    const SimTime debounce = static_cast<SimTime>(std::llround(s.debounce_ms * 1e6));
    for (std::size_t i = 0; i < channels.size(); ++i) {
      BeamChannel& ch = channels[i];
      const bool blocked = RayBlocked(ch);
      const double clearance = Clearance(ch);
      if (blocked != ch.blocked) {
        ch.blocked = blocked;
        // A change back to the output state cancels an unconfirmed one (a grazing-ray flicker).
        ch.pending_since =
            blocked == ch.output ? -1 : Interpolate(t_prev, now, ch.prev_clearance, clearance);
      }
      ch.prev_clearance = clearance;
      if (ch.pending_since >= 0 && now - ch.pending_since >= debounce) {
        const double delay_ms = s.response_delay_ms + jitter(jitter_rng);
        SimTime t_out = ch.pending_since + static_cast<SimTime>(std::llround(delay_ms * 1e6));
        t_out = std::max(t_out, ch.last_output + 1);
        ch.last_output = t_out;
        ch.output = ch.blocked;
        ch.pending_since = -1;
        beam_edges.push_back(BeamEdge{t_out, static_cast<int>(i), ch.output});
        laser_dirty = true;
      }
    }
  }

  void TrackCrossings(SimTime t_prev) {
    const double bx = config.beam_sensor.x;
    for (ActiveTarget& t : active) {
      const double x = t.body->getWorldTransform().getOrigin().x();
      const double r = 0.5 * t.spec.diameter;
      TargetTruth& gt = truth[static_cast<std::size_t>(t.id - 1)];
      if (gt.lead_cross_time < 0 && t.prev_x + r < bx && x + r >= bx) {
        gt.lead_cross_time = Interpolate(t_prev, now, t.prev_x + r - bx, x + r - bx);
      }
      if (gt.trail_cross_time < 0 && t.prev_x - r < bx && x - r >= bx) {
        gt.trail_cross_time = Interpolate(t_prev, now, t.prev_x - r - bx, x - r - bx);
      }
      t.prev_x = x;
    }
  }

  void RetireDone() {
    const double top = config.belt.top_z;
    for (auto it = active.begin(); it != active.end();) {
      const btTransform& X = it->body->getWorldTransform();
      const double x = X.getOrigin().x();
      const double z = X.getOrigin().z();
      const double tilt = std::acos(std::clamp<double>(X.getBasis().getColumn(2).z(), -1.0, 1.0));
      TargetTruth& gt = truth[static_cast<std::size_t>(it->id - 1)];
      TargetFate fate = TargetFate::kOnBelt;
      const double y = X.getOrigin().y();
      if (z < top || std::abs(y) > 0.5 * config.belt.width)
        fate = TargetFate::kFell;
      else if (tilt > 0.25 * kPi)
        fate = TargetFate::kTipped;
      else if (x > ExitX(it->spec))
        fate = TargetFate::kExited;
      if (fate == TargetFate::kOnBelt) {
        ++it;
        continue;
      }
      gt.fate = fate;
      gt.retire_time = now;
      world->removeRigidBody(it->body.get());
      it = active.erase(it);
    }
  }

  void Step() {
    const SimTime t_prev = now;
    const std::int64_t k = steps + 1;
    const SimTime t_next = TickTime(k, config.physics.rate_hz);
    const double dt = SimTimeToSeconds(t_next - t_prev);
    const double v_prev = belt_speed;
    const double v_next = SpeedAt(t_next);
    // The surface speed the solver enforces during this step: the mean over it.
    belt_surface.speed = static_cast<btScalar>(0.5 * (v_prev + v_next));
    RefreshPersistentContacts();
    world->stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
    steps = k;
    now = t_next;
    belt_position += 0.5 * (v_prev + v_next) * dt;
    belt_speed = v_next;
    const auto count =
        static_cast<std::int64_t>(std::floor(belt_position * config.encoder.pulses_per_metre));
    encoder_history.emplace_back(now, count);
    const SimTime window = SecondsToSimTime(config.encoder.window);
    while (encoder_history.size() > 2 && encoder_history[1].first <= now - window) {
      encoder_history.pop_front();
    }
    SampleBeams(t_prev);
    TrackCrossings(t_prev);
    RetireDone();
    SpawnDue();
  }

  void UpdateLaser() const {
    if (!laser_dirty) return;
    std::vector<BeamEdge> sorted = beam_edges;
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const BeamEdge& a, const BeamEdge& b) { return a.t < b.t; });
    std::vector<bool> state(channels.size(), false);
    bool out = false;
    laser_edges.clear();
    for (const BeamEdge& e : sorted) {
      state[static_cast<std::size_t>(e.beam_id)] = e.high;
      const bool any = std::find(state.begin(), state.end(), true) != state.end();
      if (any != out) {
        laser_edges.push_back(LaserEdge{e.t, any});
        out = any;
      }
    }
    laser_dirty = false;
  }
};

BenchWorld::BenchWorld(const BenchWorldConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(RequireValid(config, "BenchWorldConfig"), seed)) {}

const char* TargetFateName(TargetFate fate) {
  switch (fate) {
    case TargetFate::kPending:
      return "pending";
    case TargetFate::kOnBelt:
      return "on_belt";
    case TargetFate::kExited:
      return "exited";
    case TargetFate::kFell:
      return "fell";
    case TargetFate::kTipped:
      return "tipped";
  }
  return "?";
}
BenchWorld::~BenchWorld() = default;

void BenchWorld::Step() { impl_->Step(); }
void BenchWorld::AdvanceTo(SimTime t) {
  while (impl_->now < t) impl_->Step();
}
SimTime BenchWorld::time() const { return impl_->now; }
std::int64_t BenchWorld::step_count() const { return impl_->steps; }
SimTime BenchWorld::step_period() const {
  return static_cast<SimTime>(std::llround(1e9 / impl_->config.physics.rate_hz));
}

BenchSnapshot BenchWorld::Snapshot() const {
  BenchSnapshot s;
  s.t = impl_->now;
  s.belt_position = impl_->belt_position;
  s.belt_speed = impl_->belt_speed;
  s.targets.reserve(impl_->active.size());
  for (const ActiveTarget& t : impl_->active) {
    s.targets.push_back(TargetPose{t.id, ToEigen(t.body->getWorldTransform())});
  }
  return s;
}

double BenchWorld::BeltSpeedAt(SimTime t) const { return impl_->SpeedAt(t); }

std::int64_t BenchWorld::EncoderCount() const { return impl_->encoder_history.back().second; }

double BenchWorld::EncoderSpeed() const {
  const auto& h = impl_->encoder_history;
  const SimTime span = h.back().first - h.front().first;
  if (span <= 0) return 0.0;
  const double counts = static_cast<double>(h.back().second - h.front().second);
  return counts / impl_->config.encoder.pulses_per_metre / SimTimeToSeconds(span);
}

const std::vector<BeamEdge>& BenchWorld::beam_edges() const { return impl_->beam_edges; }
const std::vector<LaserEdge>& BenchWorld::laser_edges() const {
  impl_->UpdateLaser();
  return impl_->laser_edges;
}
const std::vector<TargetTruth>& BenchWorld::targets() const { return impl_->truth; }

Eigen::Vector3d BenchWorld::TargetVelocity(int id) const {
  for (const ActiveTarget& t : impl_->active) {
    if (t.id == id) {
      const btVector3 v = t.body->getLinearVelocity();
      return Eigen::Vector3d(v.x(), v.y(), v.z());
    }
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace silbench::sim
