// The potential terms (eqs. 1–9) against DESIGN.md's force formulas, written out here, and
// against their own potentials by numerical differentiation; then the field of one vehicle.
#include "shoal/vehicle/potentials.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

using Eigen::Vector3d;

constexpr std::uint64_t kSeed = 20160419;
constexpr int kPointsPerTerm = 2000;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// log-uniform in [lo, hi]: as many points near a singularity as far from it.
double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::exp(uniform(rng, std::log(lo), std::log(hi)));
}

Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  for (;;) {
    const Vector3d v(normal(rng), normal(rng), normal(rng));
    if (v.norm() > 1e-3) return v.normalized();
  }
}

// −∇V by central differences in 3D, with a step relative to |d| (see the tolerance below).
Vector3d minus_numerical_gradient(const std::function<double(const Vector3d&)>& potential,
                                  const Vector3d& d, double h) {
  Vector3d out;
  for (int axis = 0; axis < 3; ++axis) {
    Vector3d plus = d;
    Vector3d minus = d;
    plus(axis) += h;
    minus(axis) -= h;
    out(axis) = -(potential(plus) - potential(minus)) / (2.0 * h);
  }
  return out;
}

// The acceptance of "force = −∇V within 1e-6": 1e-6 N, or 1e-6 of |F| where the force is
// larger than 1 N. A repulsion's force grows as 1/|d|² towards 0 (1e5 N at 3 cm for k_RA =
// 100): in double precision no difference quotient meets an absolute 1e-6 there.
double gradient_tolerance(const Vector3d& force) { return 1e-6 * std::max(1.0, force.norm()); }

// One term, type-erased, with DESIGN.md's formula for its force written out independently.
struct Term {
  std::string name;
  std::function<Vector3d(const Vector3d&)> force;
  std::function<double(const Vector3d&)> potential;
  std::function<Vector3d(const Vector3d&)> design_force;  // DESIGN.md, "Forces"
  bool attractive;    // active for |d| >= boundary (else for |d| < boundary)
  double boundary_m;  // the zone's edge
  double force_scale;      // [N] k·b² (attraction) or k/b² (repulsion), for the limits
  double potential_scale;  // [J] k·b³ or k/b
};

template <class T>
Term make_term(const std::string& name, const T& term, double gain, bool attractive,
               double boundary_m, std::function<Vector3d(const Vector3d&)> design_force) {
  const double b = boundary_m;
  return Term{name,
              [term](const Vector3d& d) { return term.force(d); },
              [term](const Vector3d& d) { return term.potential(d); },
              std::move(design_force),
              attractive,
              b,
              attractive ? gain * b * b : gain / (b * b),
              attractive ? gain * b * b * b : gain / b};
}

// The six terms with parameters drawn from Table 3's ranges (and WS_min below WS_max).
std::vector<Term> random_terms(std::mt19937_64& rng) {
  const double R = uniform(rng, 4.0, 5.5), k_s = uniform(rng, 7.0, 10.0);
  const double k_p = uniform(rng, 0.08, 0.14);
  const double d_c = uniform(rng, 1.0, 2.5), k_c = uniform(rng, 0.9, 1.8);
  const double ws_max = uniform(rng, 0.4, 1.0), k_ws = uniform(rng, 80.0, 140.0);
  const double ws_min = uniform(rng, 0.2, 0.35), k_ra = uniform(rng, 80.0, 140.0);
  const double d_o = uniform(rng, 15.0, 18.0), k_o = uniform(rng, 7.0, 10.0);
  const auto n = [](const Vector3d& d) { return d.norm(); };
  return {
      make_term("swarm", SwarmPotential(R, k_s), k_s, true, R,
                [=](const Vector3d& d) -> Vector3d {
                  return n(d) >= R ? Vector3d(-k_s * std::pow(n(d) - R, 2) * d / n(d))
                                   : Vector3d::Zero();
                }),
      make_term("polygon", PolygonPotential(R, k_p), k_p, false, 2 * R,
                [=](const Vector3d& d) -> Vector3d {
                  return n(d) < 2 * R
                             ? Vector3d(k_p * (1 / std::pow(n(d), 2) - 1 / (4 * R * R)) * d / n(d))
                             : Vector3d::Zero();
                }),
      make_term("collision", CollisionPotential(d_c, k_c), k_c, false, d_c,
                [=](const Vector3d& d) -> Vector3d {
                  return n(d) < d_c
                             ? Vector3d(k_c * (1 / std::pow(n(d), 2) - 1 / (d_c * d_c)) * d / n(d))
                             : Vector3d::Zero();
                }),
      make_term("workspace", WorkspacePotential(ws_max, k_ws), k_ws, true, ws_max,
                [=](const Vector3d& d) -> Vector3d {
                  return n(d) >= ws_max
                             ? Vector3d(-k_ws * std::pow(n(d) - ws_max, 2) * d / n(d))
                             : Vector3d::Zero();
                }),
      make_term("arm_collision", ArmCollisionPotential(ws_min, k_ra), k_ra, false, ws_min,
                [=](const Vector3d& d) -> Vector3d {
                  return n(d) < ws_min ? Vector3d(k_ra * (1 / std::pow(n(d), 2) -
                                                          1 / (ws_min * ws_min)) * d / n(d))
                                       : Vector3d::Zero();
                }),
      make_term("obstacle", ObstaclePotential(d_o, k_o), k_o, false, d_o,
                [=](const Vector3d& d) -> Vector3d {
                  return n(d) < d_o
                             ? Vector3d(k_o * (1 / std::pow(n(d), 2) - 1 / (d_o * d_o)) * d / n(d))
                             : Vector3d::Zero();
                }),
  };
}

// A distance inside the zone, kept 1e-5·b off its edge (a central difference must not
// straddle the edge, where a repulsion's second derivative jumps).
double radius_in_zone(std::mt19937_64& rng, const Term& term) {
  const double b = term.boundary_m;
  return term.attractive ? uniform(rng, b * (1 + 1e-5), 4 * b)
                         : log_uniform(rng, 0.01 * b, b * (1 - 1e-5));
}

double radius_outside_zone(std::mt19937_64& rng, const Term& term) {
  const double b = term.boundary_m;
  return term.attractive ? uniform(rng, 0.0, b * (1 - 1e-9)) : uniform(rng, b, 5 * b);
}

class PotentialTermsTest : public shoal::test::ShoalTest {
 protected:
  std::mt19937_64 rng_{kSeed};
};

TEST_F(PotentialTermsTest, ForceIsTheDesignFormulaEverywhere) {
  for (int draw = 0; draw < 20; ++draw) {
    for (const Term& term : random_terms(rng_)) {
      for (int i = 0; i < kPointsPerTerm / 20; ++i) {
        const Vector3d d = uniform(rng_, 1e-3, 3.0) * term.boundary_m * random_direction(rng_);
        const Vector3d expected = term.design_force(d);
        EXPECT_LE((term.force(d) - expected).norm(), 1e-12 * std::max(1.0, expected.norm()))
            << term.name << " at d = " << d.transpose();
      }
    }
  }
}

TEST_F(PotentialTermsTest, ZeroOutsideItsZone) {
  for (const Term& term : random_terms(rng_)) {
    for (int i = 0; i < kPointsPerTerm; ++i) {
      const Vector3d d = radius_outside_zone(rng_, term) * random_direction(rng_);
      EXPECT_EQ(term.force(d), Vector3d::Zero()) << term.name << " at |d| = " << d.norm();
      EXPECT_EQ(term.potential(d), 0.0) << term.name << " at |d| = " << d.norm();
    }
    // The edge itself: the force vanishes there for both shapes.
    const Vector3d edge = term.boundary_m * Vector3d::UnitX();
    EXPECT_EQ(term.force(edge).norm(), 0.0) << term.name;
    EXPECT_EQ(term.potential(edge), 0.0) << term.name;
  }
}

TEST_F(PotentialTermsTest, ContinuousAtTheZoneBoundary) {
  for (const Term& term : random_terms(rng_)) {
    for (int i = 0; i < 100; ++i) {
      const Vector3d u = random_direction(rng_);
      for (const double delta : {1e-6, 1e-9}) {
        const double b = term.boundary_m;
        const Vector3d inside = (term.attractive ? b * (1 + delta) : b * (1 - delta)) * u;
        const Vector3d outside = (term.attractive ? b * (1 - delta) : b * (1 + delta)) * u;
        // Both sides tend to 0 as delta → 0: the jump is at most ~delta·scale.
        EXPECT_LE((term.force(inside) - term.force(outside)).norm(), 3 * delta * term.force_scale)
            << term.name << " delta " << delta;
        EXPECT_LE(std::abs(term.potential(inside) - term.potential(outside)),
                  3 * delta * term.potential_scale)
            << term.name << " delta " << delta;
        EXPECT_GT(term.force(inside).norm(), 0.0) << term.name << " is active inside";
      }
    }
  }
}

TEST_F(PotentialTermsTest, SignAndDirectionAsDesignSays) {
  for (const Term& term : random_terms(rng_)) {
    for (int i = 0; i < kPointsPerTerm; ++i) {
      const Vector3d u = random_direction(rng_);
      const Vector3d d = radius_in_zone(rng_, term) * u;
      const Vector3d f = term.force(d);
      // Along d: nothing across it.
      EXPECT_LE(f.cross(u).norm(), 1e-12 * f.norm()) << term.name;
      // Attraction pulls towards the origin of d (−d̂), repulsion pushes away from it (+d̂).
      if (term.attractive) {
        EXPECT_LT(f.dot(u), 0.0) << term.name;
      } else {
        EXPECT_GT(f.dot(u), 0.0) << term.name;
      }
      // And the potential is an energy that the force lowers: V > 0 inside the zone.
      EXPECT_GT(term.potential(d), 0.0) << term.name;
    }
  }
}

TEST_F(PotentialTermsTest, ForceIsMinusTheNumericalGradientOfThePotential) {
  for (int draw = 0; draw < 4; ++draw) {
    for (const Term& term : random_terms(rng_)) {
      for (int i = 0; i < kPointsPerTerm / 4; ++i) {
        const Vector3d d = radius_in_zone(rng_, term) * random_direction(rng_);
        const Vector3d f = term.force(d);
        const Vector3d numeric = minus_numerical_gradient(term.potential, d, 1e-6 * d.norm());
        EXPECT_LE((f - numeric).norm(), gradient_tolerance(f))
            << term.name << " at |d| = " << d.norm() << ": force " << f.transpose()
            << ", −∇V " << numeric.transpose();
      }
      // Outside the zone both are 0.
      for (int i = 0; i < 100; ++i) {
        const double b = term.boundary_m;
        const double r = term.attractive ? uniform(rng_, 0.0, 0.99 * b) : uniform(rng_, 1.01 * b, 5 * b);
        const Vector3d d = r * random_direction(rng_);
        EXPECT_EQ(minus_numerical_gradient(term.potential, d, 1e-6 * b), Vector3d::Zero())
            << term.name;
      }
    }
  }
}

TEST_F(PotentialTermsTest, RepulsionSaturatesBelowTheFloorAndStaysAGradient) {
  for (const Term& term : random_terms(rng_)) {
    if (term.attractive) continue;
    const Vector3d u = random_direction(rng_);
    const double at_floor = term.force(kMinRepulsionDistance_m * u).norm();
    for (int i = 0; i < 100; ++i) {
      const Vector3d d = log_uniform(rng_, 1e-300, 0.9 * kMinRepulsionDistance_m) * u;
      const Vector3d f = term.force(d);
      ASSERT_TRUE(f.allFinite()) << term.name << " at |d| = " << d.norm();
      EXPECT_NEAR(f.norm(), at_floor, 1e-12 * at_floor) << term.name;
      EXPECT_GT(f.dot(u), 0.0) << term.name;
      ASSERT_TRUE(std::isfinite(term.potential(d))) << term.name;
    }
    // V continues linearly below the floor. (Below ~1e-12 m a difference quotient drowns in
    // the rounding of V ≈ k/floor, so the check stops there.)
    for (int i = 0; i < 100; ++i) {
      const Vector3d d = log_uniform(rng_, 1e-12, 0.9 * kMinRepulsionDistance_m) * u;
      const Vector3d f = term.force(d);
      const Vector3d numeric = minus_numerical_gradient(term.potential, d, 1e-4 * d.norm());
      EXPECT_LE((f - numeric).norm(), gradient_tolerance(f)) << term.name << " at " << d.norm();
    }
  }
}

TEST_F(PotentialTermsTest, ZeroDistanceGivesNoNaN) {
  for (const Term& term : random_terms(rng_)) {
    // d = 0: no direction. The force is the zero vector, the potential its finite limit.
    const Vector3d f = term.force(Vector3d::Zero());
    const double v = term.potential(Vector3d::Zero());
    EXPECT_EQ(f, Vector3d::Zero()) << term.name;
    EXPECT_TRUE(std::isfinite(v)) << term.name;
    if (term.attractive) {
      EXPECT_EQ(v, 0.0) << term.name << ": d = 0 is in the free zone";
    } else {
      EXPECT_GE(v, term.potential(kMinRepulsionDistance_m * Vector3d::UnitX())) << term.name;
    }
    // The smallest representable distances still have a direction and no overflow.
    for (const double tiny : {5e-324, 1e-310, 1e-200, 1e-160}) {
      const Vector3d d(tiny, 0.0, 0.0);
      EXPECT_TRUE(term.force(d).allFinite()) << term.name << " at " << tiny;
      EXPECT_EQ(term.force(d).y(), 0.0) << term.name;
      EXPECT_TRUE(std::isfinite(term.potential(d))) << term.name << " at " << tiny;
    }
  }
}

TEST_F(PotentialTermsTest, RefusesParametersItCannotUse) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SwarmPotential(0.0, 10.0), std::invalid_argument);
  EXPECT_THROW(SwarmPotential(-5.0, 10.0), std::invalid_argument);
  EXPECT_THROW(SwarmPotential(5.0, -1.0), std::invalid_argument);
  EXPECT_THROW(PolygonPotential(nan, 0.1), std::invalid_argument);
  EXPECT_THROW(CollisionPotential(2.0, inf), std::invalid_argument);
  EXPECT_THROW(WorkspacePotential(inf, 99.5), std::invalid_argument);
  EXPECT_THROW(ArmCollisionPotential(0.0, 100.5), std::invalid_argument);
  EXPECT_THROW(ObstaclePotential(16.0, nan), std::invalid_argument);
  EXPECT_NO_THROW(ObstaclePotential(16.0, 0.0));  // k_O = 0: no avoidance, allowed
  try {
    WorkspacePotential(0.8, -2.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("k_ws"), std::string::npos) << error.what();
  }
}

// ---- the field of one vehicle -------------------------------------------------------------

PotentialParams random_params(std::mt19937_64& rng) {
  PotentialParams p;
  p.R = uniform(rng, 4.0, 5.5);
  p.k_s = uniform(rng, 7.0, 10.0);
  p.k_p = uniform(rng, 0.08, 0.14);
  p.d_c = uniform(rng, 1.0, 2.5);
  p.k_c = uniform(rng, 0.9, 1.8);
  p.ws_max = uniform(rng, 0.4, 1.0);
  p.k_ws = uniform(rng, 80.0, 140.0);
  p.k_ra = uniform(rng, 80.0, 140.0);
  p.d_o = uniform(rng, 15.0, 18.0);
  p.k_o = uniform(rng, 7.0, 10.0);
  return p;
}

// A vehicle with a few peers, its arm and some obstacle points, spread so every term is
// active in some configurations and idle in others.
struct Configuration {
  Vector3d p_W_V, p_W_Gd, p_W_B, p_W_EE;
  std::vector<Vector3d> p_W_peers, p_W_obstacles;
  PotentialInputs inputs() const {
    return {.p_W_V = p_W_V, .p_W_Gd = p_W_Gd, .p_W_peers = p_W_peers, .p_W_B = p_W_B,
            .p_W_EE = p_W_EE, .p_W_obstacles = p_W_obstacles};
  }
};

Configuration random_configuration(std::mt19937_64& rng) {
  Configuration c;
  c.p_W_V = Vector3d(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, 0, 30));
  c.p_W_Gd = c.p_W_V + uniform(rng, 0.0, 12.0) * random_direction(rng);
  const int peers = std::uniform_int_distribution<int>(0, 5)(rng);
  for (int j = 0; j < peers; ++j) c.p_W_peers.push_back(c.p_W_V + log_uniform(rng, 0.3, 14.0) * random_direction(rng));
  c.p_W_B = c.p_W_V + Vector3d(0.4, 0.0, 0.2);
  c.p_W_EE = c.p_W_B + uniform(rng, 0.1, 1.5) * random_direction(rng);
  const int obstacles = std::uniform_int_distribution<int>(0, 4)(rng);
  for (int o = 0; o < obstacles; ++o) c.p_W_obstacles.push_back(c.p_W_V + uniform(rng, 1.0, 25.0) * random_direction(rng));
  return c;
}

void expect_near(const Vector3d& actual, const Vector3d& expected, const char* what) {
  EXPECT_LE((actual - expected).norm(), 1e-12 * std::max(1.0, expected.norm()))
      << what << ": " << actual.transpose() << " vs " << expected.transpose();
}
void expect_near(double actual, double expected, const char* what) {
  EXPECT_NEAR(actual, expected, 1e-12 * std::max(1.0, std::abs(expected))) << what;
}

class PotentialFieldTest : public shoal::test::ShoalTest {
 protected:
  std::mt19937_64 rng_{kSeed + 1};
};

TEST_F(PotentialFieldTest, EachTermUsesItsDistanceAndTheTotalIsTheirSum) {
  for (int i = 0; i < 2000; ++i) {
    const PotentialParams params = random_params(rng_);
    const double ws_min = uniform(rng_, 0.2, 0.35);
    const PotentialField field(params, ws_min);
    const Configuration c = random_configuration(rng_);
    const PotentialForces f = field.forces(c.inputs());
    const PotentialEnergies v = field.energies(c.inputs());

    // Each term on its own, from the stand-alone types and DESIGN.md's distance vectors.
    const SwarmPotential swarm(params.R, params.k_s);
    const PolygonPotential polygon(params.R, params.k_p);
    const CollisionPotential collision(params.d_c, params.k_c);
    const WorkspacePotential workspace(params.ws_max, params.k_ws);
    const ArmCollisionPotential arm_collision(ws_min, params.k_ra);
    const ObstaclePotential obstacle(params.d_o, params.k_o);
    Vector3d f_polygon = Vector3d::Zero(), f_collision = Vector3d::Zero(), f_obstacle = Vector3d::Zero();
    double v_polygon = 0, v_collision = 0, v_obstacle = 0;
    for (const Vector3d& p_W_Vj : c.p_W_peers) {
      f_polygon += polygon.force(c.p_W_V - p_W_Vj);
      f_collision += collision.force(c.p_W_V - p_W_Vj);
      v_polygon += polygon.potential(c.p_W_V - p_W_Vj);
      v_collision += collision.potential(c.p_W_V - p_W_Vj);
    }
    for (const Vector3d& p_W_obs : c.p_W_obstacles) {
      f_obstacle += obstacle.force(c.p_W_V - p_W_obs);
      v_obstacle += obstacle.potential(c.p_W_V - p_W_obs);
    }
    expect_near(f.swarm, swarm.force(c.p_W_V - c.p_W_Gd), "f.swarm");
    expect_near(f.polygon, f_polygon, "f.polygon");
    expect_near(f.collision, f_collision, "f.collision");
    expect_near(f.workspace, workspace.force(c.p_W_B - c.p_W_EE), "f.workspace");
    expect_near(f.arm_collision, arm_collision.force(c.p_W_B - c.p_W_EE), "f.arm_collision");
    expect_near(f.obstacle, f_obstacle, "f.obstacle");
    expect_near(v.swarm, swarm.potential(c.p_W_V - c.p_W_Gd), "v.swarm");
    expect_near(v.polygon, v_polygon, "v.polygon");
    expect_near(v.collision, v_collision, "v.collision");
    expect_near(v.workspace, workspace.potential(c.p_W_B - c.p_W_EE), "v.workspace");
    expect_near(v.arm_collision, arm_collision.potential(c.p_W_B - c.p_W_EE), "v.arm_collision");
    expect_near(v.obstacle, v_obstacle, "v.obstacle");

    const Vector3d sum = f.swarm + f.polygon + f.collision + f.workspace + f.arm_collision + f.obstacle;
    EXPECT_LE((f.total - sum).norm(), 1e-12 * std::max(1.0, sum.norm()));
    const double v_sum = v.swarm + v.polygon + v.collision + v.workspace + v.arm_collision + v.obstacle;
    EXPECT_NEAR(v.total, v_sum, 1e-12 * std::max(1.0, std::abs(v_sum)));
  }
}

// Moving the vehicle moves its arm base with it (the end-effector is welded to the object);
// the total force is then −∇ of the field's total potential with respect to the vehicle.
TEST_F(PotentialFieldTest, TotalForceIsMinusTheGradientOfTheTotalPotential) {
  for (int i = 0; i < 1000; ++i) {
    const PotentialField field(random_params(rng_), uniform(rng_, 0.2, 0.35));
    const Configuration c = random_configuration(rng_);
    const auto total_potential = [&](const Vector3d& p_W_V) {
      Configuration moved = c;
      moved.p_W_B = c.p_W_B + (p_W_V - c.p_W_V);
      moved.p_W_V = p_W_V;
      return field.energies(moved.inputs()).total;
    };
    const Vector3d f = field.forces(c.inputs()).total;
    const Vector3d numeric = minus_numerical_gradient(total_potential, c.p_W_V, 1e-6);
    EXPECT_LE((f - numeric).norm(), gradient_tolerance(f))
        << "configuration " << i << ": force " << f.transpose() << ", −∇V " << numeric.transpose();
  }
}

TEST_F(PotentialFieldTest, TermsPointWhereTheMissionNeedsThem) {
  const PotentialParams params;  // eq. 24
  const double ws_min = VehiclesConfig{}.ws_min_m;
  const PotentialField field(params, ws_min);
  Configuration c;
  c.p_W_V = Vector3d(0, 0, 10);
  c.p_W_Gd = Vector3d(10, 0, 10);           // G_d 10 m ahead: outside R = 5
  c.p_W_peers = {Vector3d(0, 1.5, 10)};     // a peer 1.5 m to starboard: in d_c and 2R
  c.p_W_B = c.p_W_V + Vector3d(0.4, 0, 0.2);
  c.p_W_EE = c.p_W_B + Vector3d(1.0, 0, 0); // the arm overstretched forward: beyond WS_max
  c.p_W_obstacles = {Vector3d(0, -5, 10)};  // an obstacle point 5 m to port
  const PotentialForces f = field.forces(c.inputs());
  EXPECT_GT(f.swarm.x(), 0.0);          // towards G_d
  EXPECT_LT(f.polygon.y(), 0.0);        // away from the peer
  EXPECT_LT(f.collision.y(), 0.0);      // away from the peer
  EXPECT_GT(f.workspace.x(), 0.0);      // towards the end-effector
  expect_near(f.arm_collision, Vector3d::Zero(), "f.arm_collision");
  EXPECT_GT(f.obstacle.y(), 0.0);       // away from the obstacle
  // Each along its own axis, nothing across it.
  EXPECT_EQ(f.swarm.y(), 0.0);
  EXPECT_EQ(f.swarm.z(), 0.0);
  EXPECT_EQ(f.workspace.y(), 0.0);
  EXPECT_EQ(f.workspace.z(), 0.0);
  EXPECT_EQ(f.obstacle.x(), 0.0);
  EXPECT_EQ(f.obstacle.z(), 0.0);

  // The end-effector folded back close to the base: arm collision pushes the vehicle off it.
  c.p_W_EE = c.p_W_B + Vector3d(0.1, 0, 0);
  const PotentialForces folded = field.forces(c.inputs());
  EXPECT_EQ(folded.workspace, Vector3d::Zero());
  EXPECT_LT(folded.arm_collision.x(), 0.0);

  // Alone, inside the sphere, arm relaxed, nothing sensed: no force at all.
  Configuration idle;
  idle.p_W_V = Vector3d(1, 2, 3);
  idle.p_W_Gd = idle.p_W_V + Vector3d(0, 0, 4.9);
  idle.p_W_B = idle.p_W_V + Vector3d(0.4, 0, 0.2);
  idle.p_W_EE = idle.p_W_B + Vector3d(0, 0.5, 0);
  const PotentialForces none = field.forces(idle.inputs());
  EXPECT_EQ(none.total, Vector3d::Zero());
  EXPECT_EQ(field.energies(idle.inputs()).total, 0.0);
}

TEST_F(PotentialFieldTest, RefusesUnusableParameters) {
  PotentialParams params;
  params.d_c = 0.0;
  EXPECT_THROW(PotentialField(params, 0.3), std::invalid_argument);
  EXPECT_THROW(PotentialField(PotentialParams{}, 0.0), std::invalid_argument);
  params = PotentialParams{};
  params.k_o = -1.0;
  EXPECT_THROW(PotentialField(params, 0.3), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::vehicle
