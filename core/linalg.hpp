#pragma once
// Small dense linear-algebra helpers used at construction time (never in a step).

#include <Eigen/Dense>

namespace ptsurg::core {

/// Solves Aᵀ P + P A = −Q for P (Kronecker form, fine for n ≤ 8).
template <int N>
Eigen::Matrix<double, N, N> solve_lyapunov(const Eigen::Matrix<double, N, N>& a,
                                           const Eigen::Matrix<double, N, N>& q) {
  constexpr int n2 = N * N;
  Eigen::Matrix<double, n2, n2> k;
  const Eigen::Matrix<double, N, N> eye = Eigen::Matrix<double, N, N>::Identity();
  // vec(Aᵀ P) = (I ⊗ Aᵀ) vec(P), vec(P A) = (Aᵀ ⊗ I) vec(P)
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      k.template block<N, N>(i * N, j * N) = eye(i, j) * a.transpose() + a(j, i) * eye;
  Eigen::Matrix<double, n2, 1> rhs;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) rhs(j * N + i) = -q(i, j);
  const Eigen::Matrix<double, n2, 1> x = k.fullPivLu().solve(rhs);
  Eigen::Matrix<double, N, N> p;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) p(i, j) = x(j * N + i);
  return 0.5 * (p + p.transpose());
}

/// Largest real part of the eigenvalues of a square matrix.
template <class M>
double spectral_abscissa(const M& a) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(a), false);
  return es.eigenvalues().real().maxCoeff();
}

}  // namespace ptsurg::core
