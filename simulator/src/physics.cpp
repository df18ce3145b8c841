#include "cropnav/simulator/physics.hpp"

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cropnav::sim {

namespace {
// Collision groups: the chassis skips the terrain when the ground can never reach it (it
// rests on its wheels; testing its box against hundreds of terrain triangles every step
// costs more than the wheels).
constexpr int kGroupTerrain = 1 << 0;
constexpr int kGroupBody = 1 << 1;
constexpr int kGroupAll = -1;

// Per-contact ground friction: Bullet calls this for every contact point it adds or refreshes
// on a body flagged CF_CUSTOM_MATERIAL_CALLBACK (the ground when it has patches), so it works
// the same on the plane and on every height-field triangle.
bool patch_friction(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int,
                    const btCollisionObjectWrapper* b, int, int) {
  for (const btCollisionObjectWrapper* w : {a, b}) {
    const btCollisionObject* object = w->getCollisionObject();
    if (!(object->getCollisionFlags() & btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK)) continue;
    const auto* patches = static_cast<const std::vector<FrictionPatch>*>(object->getUserPointer());
    if (!patches) continue;
    const btVector3 at = 0.5 * (cp.getPositionWorldOnA() + cp.getPositionWorldOnB());
    for (const FrictionPatch& p : *patches) {
      const double dx = at.x() - p.x_m, dy = at.y() - p.y_m;
      if (dx * dx + dy * dy <= p.radius_m * p.radius_m) {
        cp.m_combinedFriction = static_cast<btScalar>(p.friction);
        break;
      }
    }
  }
  return true;
}
}  // namespace

struct PhysicsWorld::Impl {
  PhysicsOptions options;
  RobotDescription robot;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<std::unique_ptr<btTypedConstraint>> constraints;
  btRigidBody* chassis = nullptr;
  std::vector<btHingeConstraint*> left_motors, right_motors;
  double chassis_centre_height_m = 0.0;  // R origin -> chassis centre of mass, along z_chassis
  double com_x_m = 0.0;                  // x of the chassis centre of mass in R
  std::unique_ptr<btCollisionShape> chassis_box;  // child of the compound chassis shape
  WheelCommand wheels;
  int blocked_side = -1;  // set_blocked_wheel()

  btRigidBody* add_body(std::unique_ptr<btCollisionShape> shape, double mass_kg,
                        const btTransform& pose, double friction, int group = kGroupBody,
                        int mask = kGroupAll) {
    btVector3 inertia(0, 0, 0);
    if (mass_kg > 0.0) shape->calculateLocalInertia(mass_kg, inertia);
    // No motion state: poses are read from the bodies directly, and Bullet would otherwise
    // interpolate and copy every body's transform into it after each step (a few % of a
    // render-free run) for nobody. The start pose is the same either way.
    btRigidBody::btRigidBodyConstructionInfo info(mass_kg, nullptr, shape.get(), inertia);
    info.m_startWorldTransform = pose;
    info.m_friction = friction;
    info.m_rollingFriction = 0.0;
    info.m_restitution = 0.0;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    btRigidBody* body = bodies.back().get();
    body->setActivationState(DISABLE_DEACTIVATION);  // a resting robot must still respond
    world->addRigidBody(body, group, mask);
    shapes.push_back(std::move(shape));
    return body;
  }
};

PhysicsWorld::PhysicsWorld(const Terrain& terrain, const Field& field, const RobotDescription& d,
                           const Pose2& start, const PhysicsOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  m.robot = d;
  m.world = std::make_unique<btDiscreteDynamicsWorld>(&m.dispatcher, &m.broadphase, &m.solver,
                                                      &m.collision_config);
  m.world->setGravity(btVector3(0, 0, -9.81));
  m.world->getSolverInfo().m_numIterations = options.solver_iterations;

  btRigidBody* ground_body = nullptr;
  if (terrain.max_height_m == terrain.min_height_m) {
    // Flat ground: a plane touches the wheels exactly like the flat height map would, at a
    // fraction of the cost (no triangles to visit).
    btTransform plane_pose;
    plane_pose.setIdentity();
    ground_body =
        m.add_body(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), terrain.min_height_m),
                   0.0, plane_pose, 1.0, kGroupTerrain, kGroupAll);
  } else {
    // Terrain: Bullet centres the heightfield on its AABB, so the body sits at the grid centre
    // and at the middle of the height range.
    const double min_h = terrain.min_height_m - 0.01, max_h = terrain.max_height_m + 0.01;
    auto ground = std::make_unique<btHeightfieldTerrainShape>(
        terrain.nx, terrain.ny, terrain.heights.data(), static_cast<btScalar>(min_h),
        static_cast<btScalar>(max_h), 2, false);
    ground->setLocalScaling(btVector3(terrain.resolution_m, terrain.resolution_m, 1.0));
    btTransform ground_pose;
    ground_pose.setIdentity();
    ground_pose.setOrigin(btVector3(terrain.x0_m + 0.5 * (terrain.nx - 1) * terrain.resolution_m,
                                    terrain.y0_m + 0.5 * (terrain.ny - 1) * terrain.resolution_m,
                                    0.5 * (min_h + max_h)));
    ground_body = m.add_body(std::move(ground), 0.0, ground_pose, 1.0, kGroupTerrain, kGroupAll);
  }
  if (!m.options.friction_patches.empty()) {
    gContactAddedCallback = patch_friction;
    ground_body->setUserPointer(&m.options.friction_patches);
    ground_body->setCollisionFlags(ground_body->getCollisionFlags() |
                                   btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
  }

  if (options.plants_collide) {
    for (const Plant& p : field.plants) {
      const double h = std::max(0.02, p.radius_m * field.config.height_ratio);
      btTransform pose;
      pose.setIdentity();
      pose.setOrigin(btVector3(p.x_m, p.y_m, terrain.height_at(p.x_m, p.y_m) + 0.5 * h));
      m.add_body(std::make_unique<btCylinderShapeZ>(
                     btVector3(0.3 * p.radius_m, 0.3 * p.radius_m, 0.5 * h)),
                 0.0, pose, 0.8);
    }
  }

  // Robot placed a little above the ground at the start pose, level; settling is the
  // backend's job.
  const double ground_z = terrain.height_at(start.x_m, start.y_m);
  btTransform T_world_robot;
  T_world_robot.setIdentity();
  T_world_robot.setOrigin(btVector3(start.x_m, start.y_m, ground_z + 0.01));
  T_world_robot.setRotation(btQuaternion(btVector3(0, 0, 1), start.yaw_rad));
  auto in_world = [&](double x, double y, double z) {
    btTransform local;
    local.setIdentity();
    local.setOrigin(btVector3(x, y, z));
    return T_world_robot * local;
  };

  m.chassis_centre_height_m = d.chassis_clearance_m + 0.5 * d.chassis_height_m;
  // A differential-drive robot rests on its wheels and the casters behind them, so its centre
  // of mass must lie between the two (here 40 % of the way to the casters); the box itself
  // stays centred on the centre of rotation.
  m.com_x_m = d.drive == DriveType::kDifferential ? 0.4 * d.caster_x_m : 0.0;
  m.chassis_box = std::make_unique<btBoxShape>(
      btVector3(0.5 * d.chassis_length_m, 0.5 * d.chassis_width_m, 0.5 * d.chassis_height_m));
  auto compound = std::make_unique<btCompoundShape>();
  btTransform box_in_com;
  box_in_com.setIdentity();
  box_in_com.setOrigin(btVector3(-m.com_x_m, 0, 0));
  compound->addChildShape(box_in_com, m.chassis_box.get());
  btVector3 inertia(0, 0, 0);
  m.chassis_box->calculateLocalInertia(d.mass_kg, inertia);
  const btTransform chassis_pose = in_world(m.com_x_m, 0, m.chassis_centre_height_m);
  const bool ground_reaches_chassis =
      terrain.max_height_m - terrain.min_height_m > 0.5 * d.chassis_clearance_m;
  m.chassis = m.add_body(std::move(compound), d.mass_kg, chassis_pose, 0.5, kGroupBody,
                         ground_reaches_chassis ? kGroupAll : (kGroupAll & ~kGroupTerrain));
  m.chassis->setMassProps(d.mass_kg, inertia);  // the box's inertia, about the centre of mass

  // Wheels: spheres of the wheel radius on hinges about y. A sphere gives one clean contact
  // with friction on the height map; the hinge motor is the wheel-speed controller, limited
  // to the motor torque.
  std::vector<double> axle_x;
  if (d.drive == DriveType::kSkidSteer && d.wheels_per_side > 1) {
    for (int k = 0; k < d.wheels_per_side; ++k) {
      axle_x.push_back(0.5 * d.wheelbase_m - d.wheelbase_m * k / (d.wheels_per_side - 1));
    }
  } else {
    axle_x.push_back(0.0);
  }
  for (double x : axle_x) {
    for (int side = 0; side < 2; ++side) {
      const double y = (side == 0 ? 0.5 : -0.5) * d.track_m;
      btRigidBody* wheel =
          m.add_body(std::make_unique<btSphereShape>(d.wheel_radius_m), d.wheel_mass_kg,
                     in_world(x, y, d.wheel_radius_m), d.wheel_friction);
      const btVector3 pivot_in_chassis(x - m.com_x_m, y,
                                       d.wheel_radius_m - m.chassis_centre_height_m);
      auto hinge = std::make_unique<btHingeConstraint>(*m.chassis, *wheel, pivot_in_chassis,
                                                       btVector3(0, 0, 0), btVector3(0, 1, 0),
                                                       btVector3(0, 1, 0));
      hinge->enableAngularMotor(true, 0.0, d.max_wheel_torque_nm / options.rate_hz);
      m.world->addConstraint(hinge.get(), true);
      (side == 0 ? m.left_motors : m.right_motors).push_back(hinge.get());
      m.constraints.push_back(std::move(hinge));
    }
  }
  if (d.drive == DriveType::kDifferential) {
    // Ball casters: free to roll in every direction about a ball joint.
    for (int side = 0; side < 2; ++side) {
      const double y = (side == 0 ? 0.3 : -0.3) * d.track_m;
      const double r = d.caster_radius_m;
      btRigidBody* caster =
          m.add_body(std::make_unique<btSphereShape>(r), 0.3, in_world(d.caster_x_m, y, r), 0.5);
      auto joint = std::make_unique<btPoint2PointConstraint>(
          *m.chassis, *caster,
          btVector3(d.caster_x_m - m.com_x_m, y, r - m.chassis_centre_height_m),
          btVector3(0, 0, 0));
      m.world->addConstraint(joint.get(), true);
      m.constraints.push_back(std::move(joint));
    }
  }
}

PhysicsWorld::~PhysicsWorld() {
  Impl& m = *impl_;
  for (auto& c : m.constraints) m.world->removeConstraint(c.get());
  for (auto& b : m.bodies) m.world->removeRigidBody(b.get());
}

void PhysicsWorld::set_wheel_speeds(const WheelCommand& wheels) {
  Impl& m = *impl_;
  m.wheels = wheels;
  const double impulse = m.robot.max_wheel_torque_nm / m.options.rate_hz;
  // The hinge motor drives body B (the wheel) relative to A (the chassis) about +y; positive
  // rotation about +y rolls the wheel forward.
  for (auto* h : m.left_motors) h->enableAngularMotor(true, -wheels.left_radps, impulse);
  for (auto* h : m.right_motors) h->enableAngularMotor(true, -wheels.right_radps, impulse);
  if (m.blocked_side == 0 && !m.left_motors.empty())
    m.left_motors.front()->enableAngularMotor(true, 0.0, impulse);
  if (m.blocked_side == 1 && !m.right_motors.empty())
    m.right_motors.front()->enableAngularMotor(true, 0.0, impulse);
}

void PhysicsWorld::set_blocked_wheel(int side) {
  impl_->blocked_side = side;
  set_wheel_speeds(impl_->wheels);
}

void PhysicsWorld::step() {
  // maxSubSteps = 0: exactly one step of the given length, no interpolation.
  impl_->world->stepSimulation(static_cast<btScalar>(1.0 / impl_->options.rate_hz), 0);
}

double PhysicsWorld::step_s() const { return 1.0 / impl_->options.rate_hz; }

void PhysicsWorld::robot_transform(double T[16]) const {
  const btTransform& Tc = impl_->chassis->getCenterOfMassTransform();
  const btMatrix3x3& R = Tc.getBasis();
  const btVector3 origin = Tc * btVector3(-impl_->com_x_m, 0, -impl_->chassis_centre_height_m);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T[r * 4 + c] = R[r][c];
    T[r * 4 + 3] = origin[r];
  }
  T[12] = T[13] = T[14] = 0.0;
  T[15] = 1.0;
}

Pose3 PhysicsWorld::robot_pose() const {
  double T[16];
  robot_transform(T);
  Pose3 p;
  p.x_m = T[3];
  p.y_m = T[7];
  p.z_m = T[11];
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  p.pitch_rad = std::asin(std::clamp(-T[8], -1.0, 1.0));
  p.roll_rad = std::atan2(T[9], T[10]);
  p.yaw_rad = std::atan2(T[4], T[0]);
  return p;
}

void PhysicsWorld::robot_velocity(double& v_mps, double& omega_radps) const {
  const btRigidBody* c = impl_->chassis;
  const btMatrix3x3& R = c->getCenterOfMassTransform().getBasis();
  const btVector3 forward = R.getColumn(0);
  const btVector3 up = R.getColumn(2);
  v_mps = c->getLinearVelocity().dot(forward);
  omega_radps = c->getAngularVelocity().dot(up);
}

}  // namespace cropnav::sim
