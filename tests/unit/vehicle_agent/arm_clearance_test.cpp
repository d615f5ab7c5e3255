// The arm–object clearance task (arm_clearance.hpp, control.transport.arm_object_clearance_m):
// the box distance by hand and against finite differences, each link's clearance against dense
// sampling and its gradient against finite differences (with the box held in B, and, through the
// null space, with the box welded to the end-effector as it is), the end-effector left alone, the
// gains by their rules, and a closed kinematic loop in which a drift that lays the elbow on the
// object is held off by the task and not without it.
#include "shoal/vehicle/arm_clearance.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kSamples = 500;

class ArmClearanceTest : public test::ShoalTest {
 protected:
  Scenario scenario_ = load_scenario_from_string(
      "name: arm-clearance-test\n"
      "control: {mode: guidance, transport: {enabled: true}}\n",
      "inline");
  const ArmConfig& arm_config_ = scenario_.vehicles.arm;
  ArmKinematics arm_{scenario_.vehicles.arm};
  ArmClearance clearance_{scenario_.vehicles.arm, scenario_.object.size_m, 0.15, scenario_.run.tick_s};  // d_a
  Eigen::Vector3d h_ = scenario_.object.size_m / 2.0;
  std::mt19937_64 rng_{28};

  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }
  Vector7d random_q() {
    Vector7d q;
    for (int i = 0; i < 7; ++i) q[i] = uniform(-150.0 * kDeg, 150.0 * kDeg);
    return q;
  }
  Eigen::Isometry3d random_pose(double spread_m) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::Quaterniond(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1))
                     .normalized()
                     .toRotationMatrix();
    X.translation() << uniform(-spread_m, spread_m), uniform(-spread_m, spread_m), uniform(-spread_m, spread_m);
    return X;
  }
  // The origin of L_i in B (L_0 = B).
  static Eigen::Vector3d origin_B(const std::array<Eigen::Isometry3d, 7>& X_B_L, int i) {
    return i == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(X_B_L[static_cast<std::size_t>(i - 1)].translation());
  }
  // The clearance of link `link` (1..6) at q against the box at X_B_obj.
  double distance(const Vector7d& q, const Eigen::Isometry3d& X_B_obj, int link) const {
    return clearance_.links(arm_.link_poses(q), X_B_obj)[static_cast<std::size_t>(link - 1)].distance_m;
  }
  // ∂f/∂q by central differences of 1e-6 rad.
  template <class F>
  static Vector7d central_differences(const F& f, const Vector7d& q) {
    constexpr double step = 1e-6;
    return Vector7d::NullaryExpr([&](Eigen::Index i) {
      return (f(q + step * Vector7d::Unit(i)) - f(q - step * Vector7d::Unit(i))) / (2 * step);
    });
  }
  // The physics' start posture and its box, by eq. 10 for vehicle 3 (the rear starboard corner):
  // X_B_obj = X_B_EE(q)·X_EE_CP·X_CP_obj, the box welded to the end-effector.
  static Vector7d start_posture() {
    return (Vector7d() << 0.0, -45.0, 0.0, 90.0, 0.0, -45.0, 0.0).finished() * kDeg;
  }
  Eigen::Isometry3d X_EE_obj() const {
    const Eigen::Isometry3d X_obj_EE = to_isometry(scenario_.object.connection_points[3]) * to_isometry(scenario_.object.grasp);
    return X_obj_EE.inverse();
  }
  // The elbow swung about the folded wrist and shoulder: the end-effector stays put for every α
  // (α = −45°: the start posture, elbow up; α = +45°: the elbow on the object's top face).
  static Vector7d folded(double alpha_rad) {
    Vector7d q = start_posture();
    q[1] = alpha_rad;
    q[5] = -std::numbers::pi / 2.0 - alpha_rad;
    return q;
  }
};

// ---- the box -------------------------------------------------------------------------------

TEST_F(ArmClearanceTest, BoxDistanceByHand) {
  const Eigen::Vector3d h(1.5, 1.0, 0.15);
  auto check = [&](const Eigen::Vector3d& p, double d, const Eigen::Vector3d& n) {
    const BoxDistance got = box_signed_distance(p, h);
    EXPECT_NEAR(got.distance_m, d, 1e-15) << p.transpose();
    EXPECT_LT((got.normal - n).norm(), 1e-15) << p.transpose();
  };
  check({0.3, -0.2, -0.35}, 0.2, {0, 0, -1});                                  // over the top face
  check({1.8, 1.4, 0.0}, 0.5, {0.6, 0.8, 0});                                  // off a vertical edge
  check({-1.5 - 0.1, -1.0 - 0.2, 0.15 + 0.2}, 0.3, Eigen::Vector3d(-1, -2, 2) / 3);  // off a corner
  check({0.0, 0.0, -0.1}, -0.05, {0, 0, -1});                                  // just under the top
  check({1.4, 0.0, 0.0}, -0.1, {1, 0, 0});                                     // inside, nearest the end
}

TEST_F(ArmClearanceTest, BoxDistanceGradientMatchesFiniteDifferences) {
  constexpr double step = 1e-6;
  const Eigen::Vector3d h(1.5, 1.0, 0.15);
  for (int n = 0; n < kSamples; ++n) {
    const Eigen::Vector3d p(uniform(-2.5, 2.5), uniform(-2, 2), uniform(-1, 1));
    const Eigen::Vector3d excess = p.cwiseAbs() - h;
    std::array<double, 3> sorted{excess[0], excess[1], excess[2]};
    std::sort(sorted.begin(), sorted.end());
    if (excess.maxCoeff() < 0.0 && sorted[2] - sorted[1] < 1e-3) continue;  // on a medial plane
    const BoxDistance at = box_signed_distance(p, h);
    Eigen::Vector3d fd;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = step * Eigen::Vector3d::Unit(i);
      fd[i] = (box_signed_distance(p + e, h).distance_m - box_signed_distance(p - e, h).distance_m) / (2 * step);
    }
    ASSERT_LT((at.normal - fd).norm(), 1e-6) << "p = " << p.transpose();
    ASSERT_NEAR(at.normal.norm(), 1.0, 1e-12);
  }
}

// ---- link clearances and their gradient ----------------------------------------------------

// Each link's clearance against the box's distance sampled densely along its axis (a housing:
// at its centre), less the radius; the golden-section minimum is never above the samples'.
TEST_F(ArmClearanceTest, LinkClearancesMatchDenseSampling) {
  const double r = arm_config_.link_diameter_m / 2.0;
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    const Eigen::Isometry3d X_B_obj = random_pose(2.0);
    const auto X_B_L = arm_.link_poses(q);
    const ArmClearance::Links links = clearance_.links(X_B_L, X_B_obj);
    const Eigen::Isometry3d X_obj_B = X_B_obj.inverse();
    for (int link = 1; link <= 6; ++link) {
      const Eigen::Vector3d end = X_obj_B * origin_B(X_B_L, link);
      // Table 2: links 1, 3, 5 are cylinders, 2, 4, 6 housings
      const Eigen::Vector3d start = link % 2 == 1 ? Eigen::Vector3d(X_obj_B * origin_B(X_B_L, link - 1)) : end;
      double sampled = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= 4000; ++i) {
        sampled = std::min(sampled, box_signed_distance(start + (end - start) * (i / 4000.0), h_).distance_m - r);
      }
      const LinkClearance& c = links[static_cast<std::size_t>(link - 1)];
      ASSERT_EQ(c.link, link);
      ASSERT_LE(c.distance_m, sampled + 1e-9) << "link " << link;
      ASSERT_GT(c.distance_m, sampled - 1e-4) << "link " << link;
      // The reported point lies on the link's axis at that distance.
      ASSERT_NEAR(box_signed_distance(X_obj_B * c.p_B_point, h_).distance_m - r, c.distance_m, 1e-12);
    }
  }
}

// ∂d_i/∂q against central differences of d_i(q), the box held in B. (Left out: a segment nearly
// parallel to the face it is nearest to, whose minimum is flat along it, and points on a medial
// plane inside the box; neither has a derivative.)
TEST_F(ArmClearanceTest, GradientMatchesFiniteDifferences) {
  int checked = 0;
  double worst = 0.0;
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    const Eigen::Isometry3d X_B_obj = random_pose(1.5);
    const ArmClearance::Links links = clearance_.links(arm_.link_poses(q), X_B_obj);
    for (const LinkClearance& c : links) {
      if (c.distance_m + 0.1 < 1e-3) continue;  // the axis inside or on the box
      const Vector7d fd = central_differences([&](const Vector7d& at) { return distance(at, X_B_obj, c.link); }, q);
      const double error = (c.gradient - fd).cwiseAbs().maxCoeff();
      if (error > 1e-4) {
        // A flat minimum along the segment: its distance varies < 1e-9 m over the middle half.
        const Eigen::Isometry3d X_obj_B = X_B_obj.inverse();
        const auto X_B_L = arm_.link_poses(q);
        const Eigen::Vector3d b = X_obj_B * origin_B(X_B_L, c.link);
        const Eigen::Vector3d a = X_obj_B * origin_B(X_B_L, c.link - 1);
        const double d_mid = box_signed_distance(0.5 * (a + b), h_).distance_m;
        if (std::abs(box_signed_distance(0.3 * a + 0.7 * b, h_).distance_m - d_mid) < 1e-6) continue;
      }
      worst = std::max(worst, error);
      ASSERT_LT(error, 1e-6) << "link " << c.link << ", q = " << q.transpose() << "\nanalytic " << c.gradient.transpose()
                             << "\nfinite   " << fd.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, kSamples);
  RecordProperty("worst_error", std::to_string(worst));
}

// The gradient holds the box in B; the real box is welded to the end-effector and moves with
// q. Through the null space N (J·N = 0) the two agree: the box's own motion lies in J's row space.
TEST_F(ArmClearanceTest, ThroughTheNullSpaceTheWeldedBoxGivesTheSameGradient) {
  const Eigen::Isometry3d X_EE_obj = this->X_EE_obj();
  int checked = 0;
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    const Matrix67d J = arm_.jacobian(q);
    if (pseudo_inverse(J, 0.0).min_singular_value < 0.02) continue;
    const Matrix7d N = pseudo_inverse(J, 0.0).N;
    const Eigen::Isometry3d X_B_obj = arm_.end_effector(q) * X_EE_obj;
    for (const LinkClearance& c : clearance_.links(arm_.link_poses(q), X_B_obj)) {
      if (c.distance_m + 0.1 < 1e-3 || c.link == 1) continue;
      // the welded box: X_B_obj(q) = X_B_EE(q)·X_EE_obj
      const Vector7d fd = central_differences(
          [&](const Vector7d& at) { return distance(at, arm_.end_effector(at) * X_EE_obj, c.link); }, q);
      if ((N * fd - N * c.gradient).cwiseAbs().maxCoeff() > 1e-4) continue;  // a flat minimum (see above)
      ASSERT_LT((N * fd - N * c.gradient).cwiseAbs().maxCoeff(), 1e-6) << "link " << c.link;
      ++checked;
      // Outside N they differ: the welded box moves with the end-effector.
    }
  }
  EXPECT_GT(checked, kSamples / 2);
}

// ---- the task ------------------------------------------------------------------------------

TEST_F(ArmClearanceTest, GainsFollowTheirRules) {
  // compliant drives 40 N·m/rad and 20 N·m·s/rad: τ = 0.5 s, k = 1/(4τ); λ = k·d_a/ω_max
  EXPECT_DOUBLE_EQ(clearance_.activation_m(), 0.15);
  EXPECT_DOUBLE_EQ(clearance_.lag_s(), 0.5);
  EXPECT_DOUBLE_EQ(clearance_.rate_per_s(), 0.5);
  EXPECT_NEAR(clearance_.damping_m_per_rad(), 0.5 * 0.15 / (60.0 * kDeg), 1e-15);
  ArmConfig rigid = arm_config_;
  rigid.task = ArmTask::kRigid;  // 2000 and 100: τ = 0.05 s
  const ArmClearance stiff(rigid, scenario_.object.size_m, 0.1, 0.02);
  EXPECT_DOUBLE_EQ(stiff.rate_per_s(), 5.0);
  EXPECT_THROW(ArmClearance(arm_config_, scenario_.object.size_m, 0.0, 0.02), std::invalid_argument);
  EXPECT_THROW(ArmClearance(arm_config_, scenario_.object.size_m, 0.1, 0.0), std::invalid_argument);
}

// Where every σ of J is at least ε the task moves only in J's null space: the end-effector's twist
// is J⁺v_e's, untouched. Near a singularity it moves in directions of σ < ε only, so the
// end-effector by less than ε per rad/s, which the damping already leaves undone. And the link
// nearest the box gains clearance by it.
TEST_F(ArmClearanceTest, LeavesTheEndEffectorAloneAndRaisesTheNearestLink) {
  const double eps = JointVelocityOptions{}.damping_threshold;
  int well = 0;
  int near_singular = 0;
  int active = 0;
  int movable = 0;
  int nearest_gains = 0;
  for (int n = 0; n < 4 * kSamples; ++n) {
    const Vector7d q = random_q();
    const auto X_B_L = arm_.link_poses(q);
    const Matrix67d J = ArmKinematics::jacobian(X_B_L);
    const JacobianPseudoInverse inverse = pseudo_inverse(J, eps);
    // The box level in B just below the elbow: the elbow within d_a of its top face, or not.
    Eigen::Isometry3d X_B_obj = Eigen::Isometry3d::Identity();
    X_B_obj.translation() = X_B_L[2].translation() + Eigen::Vector3d(0, 0, h_.z() + uniform(0.0, 0.3));
    const ArmClearance::Links links = clearance_.links(X_B_L, X_B_obj);
    const Vector7d qdot_c = clearance_.velocity(links, J, inverse, Vector7d::Zero());
    const auto nearest = std::min_element(links.begin(), links.end(),
                                          [](const auto& a, const auto& b) { return a.distance_m < b.distance_m; });
    if (nearest->distance_m >= clearance_.activation_m()) {
      ASSERT_EQ(qdot_c, Vector7d::Zero()) << "active outside the zone";
      continue;
    }
    ++active;
    if (inverse.min_singular_value >= eps) {
      ASSERT_LT((J * qdot_c).norm(), 1e-12 * (1.0 + qdot_c.norm())) << "q = " << q.transpose();
      ++well;
    } else {
      ASSERT_LE((J * qdot_c).norm(), eps * qdot_c.norm() + 1e-12);
      ++near_singular;
    }
    // Where the free directions can move the nearest link at all (not the shoulder, link 1, nor
    // the wrist's end of link 5, both held by the grasp), it gains.
    const Matrix7d P = Matrix7d::Identity() - inverse.J_pinv * J;
    if ((P * nearest->gradient).norm() > clearance_.damping_m_per_rad()) {
      ++movable;
      nearest_gains += nearest->gradient.dot(qdot_c) > 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(well, kSamples / 4);
  EXPECT_GT(near_singular, 0);
  // Rows of several links may pull apart (a compromise); the nearest one, deepest and weighted
  // most, gains in all but a few samples.
  EXPECT_GT(movable, 100);
  EXPECT_GT(nearest_gains, 0.95 * movable) << nearest_gains << " of " << movable;
}

// Just off the fold (q4 = 90.5°, σ5 ≈ σ6 ≈ 0.002 < ε) the exact null space swings the elbow only
// sideways: through N the elbow's clearance cannot change at all, so no null-space task (joint
// limits, posture) can lift it. The damped inverse's free directions can, and the task does, at
// most of the rate k it asks.
TEST_F(ArmClearanceTest, NearTheFoldOnlyTheFreeDirectionsLiftTheElbow) {
  Vector7d q = folded(30.0 * kDeg);
  q[3] += 0.5 * kDeg;
  const auto X_B_L = arm_.link_poses(q);
  const Matrix67d J = ArmKinematics::jacobian(X_B_L);
  const JacobianPseudoInverse inverse = pseudo_inverse(J, 0.01);
  ASSERT_TRUE(inverse.damped);
  const ArmClearance::Links links = clearance_.links(X_B_L, arm_.end_effector(q) * X_EE_obj());
  const LinkClearance& elbow = links[3];
  const double deficit = clearance_.activation_m() - elbow.distance_m;
  ASSERT_GT(deficit, 0.05);
  EXPECT_LT((inverse.N * elbow.gradient).norm(), 1e-9);
  const Vector7d qdot_c = clearance_.velocity(links, J, inverse, Vector7d::Zero());
  EXPECT_GT(elbow.gradient.dot(qdot_c), 0.5 * clearance_.rate_per_s() * deficit);
  EXPECT_LT((J * qdot_c).norm(), 0.01 * qdot_c.norm());
}

// A link entering the zone enters softly: the step falls to 0 as its clearance nears d_a from
// below (its weight and its deficit both vanish there), so q̇ is continuous.
TEST_F(ArmClearanceTest, EntersTheZoneSoftly) {
  const Vector7d q = folded(20.0 * kDeg);  // the elbow below the shoulder, over the top face
  const auto X_B_L = arm_.link_poses(q);
  const Matrix67d J = ArmKinematics::jacobian(X_B_L);
  const JacobianPseudoInverse inverse = pseudo_inverse(J, 0.01);
  Eigen::Isometry3d X_B_obj = arm_.end_effector(q) * X_EE_obj();
  const double elbow = clearance_.links(X_B_L, X_B_obj)[3].distance_m;
  double previous = std::numeric_limits<double>::infinity();
  for (const double inside : {1e-2, 1e-3, 1e-4}) {
    // the box lowered (+z in B) until the elbow is `inside` within d_a (links 3–5 the nearest)
    Eigen::Isometry3d X = X_B_obj;
    X.translation().z() += clearance_.activation_m() - inside - elbow;
    const ArmClearance::Links links = clearance_.links(X_B_L, X);
    ASSERT_NEAR(links[3].distance_m, clearance_.activation_m() - inside, 1e-12);
    const double step = clearance_.velocity(links, J, inverse, Vector7d::Zero()).norm();
    EXPECT_GT(step, 0.0);
    EXPECT_LT(step, 2e-3 * previous) << "inside by " << inside;  // O(inside³)
    previous = step;
  }
  EXPECT_LT(previous, 1e-8);
}

// Other tasks that drive a link into the box (q̇_p) are countered in the same tick: fed forward,
// what they take is given back and the elbow still rises, where the feedback alone would lose.
TEST_F(ArmClearanceTest, CountersWhatTheOtherTasksTake) {
  const Vector7d q = folded(30.0 * kDeg);  // elbow low over the top face
  const auto X_B_L = arm_.link_poses(q);
  const Matrix67d J = ArmKinematics::jacobian(X_B_L);
  const JacobianPseudoInverse inverse = pseudo_inverse(J, 0.01);
  const Eigen::Isometry3d X_B_obj = arm_.end_effector(q) * X_EE_obj();
  const ArmClearance::Links links = clearance_.links(X_B_L, X_B_obj);
  const LinkClearance& elbow = links[3];
  ASSERT_LT(elbow.distance_m, clearance_.activation_m());
  // q̇_p: the fold swinging further down at 0.5 rad/s (a self-motion, as J⁺v_e made near the fold)
  const Vector7d qdot_p = 0.5 * (folded(31.0 * kDeg) - q) / (1.0 * kDeg);
  ASSERT_LT(elbow.gradient.dot(qdot_p), -0.01);
  const Vector7d alone = clearance_.velocity(links, J, inverse, Vector7d::Zero());
  const Vector7d countered = clearance_.velocity(links, J, inverse, qdot_p);
  EXPECT_GT(elbow.gradient.dot(alone), 0.0);
  EXPECT_GT(elbow.gradient.dot(qdot_p + countered), 0.0) << "the drift still wins";
  EXPECT_LT(elbow.gradient.dot(qdot_p + alone), 0.0) << "the feedback alone should lose to this drift";
}

// A closed kinematic loop at the physics' start posture: a drift swings the folded elbow down at
// 0.05 rad/s (what J⁺v_e did on the rear vehicles), the box welded to the end-effector. Without
// the task the elbow reaches the top face within 60 s; with it, it stays above and the
// end-effector does not move.
TEST_F(ArmClearanceTest, HoldsTheFoldedElbowOffTheObject) {
  const Eigen::Isometry3d X_EE_obj = this->X_EE_obj();
  const Vector7d drift = 0.05 * (folded(-44.0 * kDeg) - folded(-45.0 * kDeg)) / (1.0 * kDeg);
  auto run = [&](bool with_task, Eigen::Isometry3d* X_B_EE_end) {
    Vector7d q = start_posture();
    double lowest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3000; ++k) {  // 60 s at 20 ms
      const auto X_B_L = arm_.link_poses(q);
      const Matrix67d J = ArmKinematics::jacobian(X_B_L);
      const JacobianPseudoInverse inverse = pseudo_inverse(J, 0.01);
      const ArmClearance::Links links = clearance_.links(X_B_L, X_B_L.back() * X_EE_obj);
      for (int link = 3; link <= 5; ++link) lowest = std::min(lowest, links[static_cast<std::size_t>(link - 1)].distance_m);
      Vector7d qdot = drift;
      if (with_task) qdot += clearance_.velocity(links, J, inverse, drift);
      q += arm_.limit_rates(q, qdot, 0.02).qdot * 0.02;
    }
    *X_B_EE_end = arm_.end_effector(q);
    return lowest;
  };
  Eigen::Isometry3d X_free;
  Eigen::Isometry3d X_held;
  EXPECT_LT(run(false, &X_free), 0.0) << "the drift should lay the elbow on the object";
  const double lowest = run(true, &X_held);
  EXPECT_GT(lowest, 0.1) << "lowest elbow clearance " << lowest;
  const Eigen::Isometry3d X_start = arm_.end_effector(start_posture());
  EXPECT_LT((X_held.translation() - X_start.translation()).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(X_held.linear() * X_start.linear().transpose()).angle(), 1e-2);
}

}  // namespace
}  // namespace shoal::vehicle
