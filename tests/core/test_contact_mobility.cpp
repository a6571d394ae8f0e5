// ContactMobility: the Woodbury solve of W y = r equals the solve of the whole W, with released
// arms decoupled, and an arm at a singularity falls back to the whole factor.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>
#include <vector>

#include "coop/core/math/quaternion.hpp"
#include "coop/core/sim/contact_mobility.hpp"

namespace coop {
namespace {

struct Case {
  std::vector<Mat3> mobility;
  std::vector<Vec3> offset;
  std::vector<bool> attached;
  double mass_kg = 0.1;
  Mat3 inertia_world = Vec3(6.25e-5, 6.25e-5, 1.25e-4).asDiagonal();
};

// W written out block by block, as the plant's equations define it.
Eigen::MatrixXd wholeMatrix(const Case& c) {
  const std::size_t n = c.mobility.size();
  Eigen::MatrixXd w =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(3 * n), static_cast<Eigen::Index>(3 * n));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < n; ++k) {
      Mat3 block = Mat3::Identity() / c.mass_kg +
                   skew(c.offset[i]) * c.inertia_world.inverse() * skew(c.offset[k]).transpose();
      if (i == k) {
        block += c.mobility[i];
      }
      if (!c.attached[i] || !c.attached[k]) {
        block = i == k ? Mat3(Mat3::Identity()) : Mat3(Mat3::Zero());
      }
      w.block<3, 3>(static_cast<Eigen::Index>(3 * i), static_cast<Eigen::Index>(3 * k)) = block;
    }
  }
  return w;
}

Case randomCase(std::size_t arms, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Case c;
  for (std::size_t i = 0; i < arms; ++i) {
    Mat3 a;
    for (int e = 0; e < 9; ++e) {
      a(e / 3, e % 3) = u(rng);
    }
    // Symmetric positive definite, eigenvalues of the size an Omni's tip mobility has [1/kg].
    c.mobility.push_back(a * a.transpose() + 2.0 * Mat3::Identity());
    c.offset.push_back(0.05 * Vec3(u(rng), u(rng), u(rng)));
    c.attached.push_back(true);
  }
  return c;
}

Eigen::VectorXd solveBy(ContactMobility& m, const Case& c, const Eigen::VectorXd& r) {
  for (std::size_t i = 0; i < c.mobility.size(); ++i) {
    m.setArm(i, c.mobility[i], c.offset[i], c.attached[i]);
  }
  m.factor(c.mass_kg, c.inertia_world);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(r.size());
  m.solve(r, y);
  return y;
}

TEST(ContactMobility, TheArmsSolveIsTheWholeSolve) {
  std::mt19937 rng(7);
  for (const std::size_t arms : {1u, 3u, 8u, 24u}) {
    const Case c = randomCase(arms, rng);
    ContactMobility m(arms);
    const Eigen::VectorXd r = Eigen::VectorXd::Random(static_cast<Eigen::Index>(3 * arms));
    const Eigen::VectorXd y = solveBy(m, c, r);
    EXPECT_TRUE(m.factoredByArms()) << arms << " arms";
    const Eigen::VectorXd expected = wholeMatrix(c).ldlt().solve(r);
    EXPECT_LT((y - expected).norm(), 1e-10 * expected.norm()) << arms << " arms";
  }
}

TEST(ContactMobility, AReleasedArmIsDecoupled) {
  std::mt19937 rng(11);
  Case c = randomCase(4, rng);
  c.attached[2] = false;
  ContactMobility m(4);
  const Eigen::VectorXd r = Eigen::VectorXd::Random(12);
  const Eigen::VectorXd y = solveBy(m, c, r);
  EXPECT_EQ(Vec3(y.segment<3>(6)), Vec3(r.segment<3>(6)));
  const Eigen::VectorXd expected = wholeMatrix(c).ldlt().solve(r);
  EXPECT_LT((y - expected).norm(), 1e-10 * expected.norm());
}

// A_i of rank 2 (the arm's Jacobian singular): the identity cannot invert it, the whole W (made
// definite by the object's terms) still solves.
TEST(ContactMobility, AnArmAtASingularityFallsBackToTheWholeFactor) {
  std::mt19937 rng(13);
  Case c = randomCase(3, rng);
  c.mobility[1] = Vec3(5.0, 3.0, 0.0).asDiagonal();
  ContactMobility m(3);
  const Eigen::VectorXd r = Eigen::VectorXd::Random(9);
  const Eigen::VectorXd y = solveBy(m, c, r);
  EXPECT_FALSE(m.factoredByArms());
  const Eigen::VectorXd expected = wholeMatrix(c).ldlt().solve(r);
  EXPECT_LT((y - expected).norm(), 1e-10 * expected.norm());
}

}  // namespace
}  // namespace coop
