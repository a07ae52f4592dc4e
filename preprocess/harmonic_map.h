#pragma once
/// \file
/// The interior correspondence of Kim et al. 2016 (Sec. 3.1.3): deform M1 so that its inner
/// surface lands on I2 while E stays fixed, minimizing the Dirichlet energy of the deformation.
///
/// The energy is discretised with linear (P1) elements on M1: E(u) = 1/2 uᵀ K u per coordinate,
/// where K is the stiffness matrix, K_ij = -1/6 Σ l_kl cot θ_kl over the tets containing edge
/// ij (l_kl: length of the opposite edge kl, θ_kl: dihedral angle at it) — the "cotangent
/// formula" for tets. K is symmetric positive semi-definite; its rows sum to zero; -K is the
/// cotangent Laplacian (libigl's `cotmatrix` sign convention).
///
/// Boundary conditions are per vertex and per coordinate, which is what makes the floor exact:
/// a floor vertex fixes y = 0 and leaves x and z free (natural boundary condition), so it
/// slides on the floor.

#include <Eigen/SparseCore>
#include <array>
#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/tet_mesh.h"

namespace hoi::pre {

/// Assembles K (#V × #V) on `mesh` from per-tet gradients of the barycentric functions,
/// K_local = V_t G Gᵀ, which equals the cotangent formula above.
Eigen::SparseMatrix<double> stiffness_matrix(const geo::TetMesh& mesh);

/// The cotangent formula itself for one tet: the 4×4 local stiffness. Used by tests to
/// show the two assemblies agree.
Eigen::Matrix4d cotangent_local_stiffness(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                          const Vec3& p3);

/// Which coordinates of which vertices are fixed: fixed[c][v] for coordinate c of vertex v.
using FixedMask = std::array<std::vector<char>, 3>;

struct HarmonicSummary {
  int factorizations = 0;  ///< one per distinct coordinate mask (1 or 2)
  int free_unknowns = 0;   ///< summed over coordinates
};

/// Minimizes the Dirichlet energy over the free coordinates; fixed coordinates take their
/// values from `values` (#V positions; the free entries are ignored). Returns the solved
/// positions. Fails if a connected part of the mesh has no fixed vertex (singular system).
Result<std::vector<Vec3>> solve_harmonic(const Eigen::SparseMatrix<double>& stiffness,
                                         const FixedMask& fixed, const std::vector<Vec3>& values,
                                         HarmonicSummary* summary = nullptr);

}  // namespace hoi::pre
