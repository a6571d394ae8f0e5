#pragma once
// C(q, qdot) from the partial derivatives of M(q) by Christoffel symbols of the first kind:
//   C_kj = sum_i 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) qdot_i.
// This is the one factorization of the Coriolis terms for which Mdot - 2C is skew-symmetric
// (Property 2), which is why arms derive C here instead of copying a printed one.

#include <Eigen/Core>

namespace coop {

template <int Dof>
Eigen::Matrix<double, Dof, Dof> christoffelCoriolis(
    const Eigen::Matrix<double, Dof, Dof> (&inertia_partials)[Dof],
    const Eigen::Matrix<double, Dof, 1>& qdot) noexcept {
  Eigen::Matrix<double, Dof, Dof> c = Eigen::Matrix<double, Dof, Dof>::Zero();
  for (int k = 0; k < Dof; ++k) {
    for (int j = 0; j < Dof; ++j) {
      double sum = 0.0;
      for (int i = 0; i < Dof; ++i) {
        sum += 0.5 *
               (inertia_partials[i](k, j) + inertia_partials[j](k, i) - inertia_partials[k](i, j)) *
               qdot(i);
      }
      c(k, j) = sum;
    }
  }
  return c;
}

}  // namespace coop
