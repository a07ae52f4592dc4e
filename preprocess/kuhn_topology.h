#pragma once
/// \file
/// Digital topology on the Kuhn (Freudenthal) triangulation of a voxel grid: every cube split
/// into six tetrahedra around its main diagonal (0,0,0)–(1,1,1), the triangulation that
/// marching_tets.h extracts surfaces on. Topology is read off the grid as simplicial
/// complexes: a set X of grid points stands for its full subcomplex K[X] (every simplex whose
/// vertices all lie in X), and marching tetrahedra on values that are negative exactly on X
/// bounds a solid that deformation-retracts onto K[X]. A test of "simple points" made in this
/// triangulation therefore agrees with the extracted surface by construction — unlike a 26/6
/// test on the cube grid, whose adjacency marching cubes or tetrahedra do not share.
///
/// A grid point has 14 neighbours in the triangulation: ±(1,0,0), ±(0,1,0), ±(0,0,1),
/// ±(1,1,0), ±(1,0,1), ±(0,1,1), ±(1,1,1). Its link is a triangulated 2-sphere on them
/// (24 triangles, 36 edges). Adding a point v to X (or removing it) changes the homotopy type
/// of neither K[X] nor the complement's full subcomplex iff the part of the link spanned by
/// X's neighbours is contractible; for a full subcomplex A of a 2-sphere with complement B
/// that holds iff A and B are both non-empty and connected (Alexander duality: the reduced
/// H0 of B is H1 of A). Bertrand & Malandain 1994 give the cube-grid analogue.

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace hoi::pre::kuhn {

inline constexpr int kNeighbours = 14;

/// Offsets (dx, dy, dz) of the 14 neighbours; neighbour k is bit k of a mask. Neighbour
/// 2m + 1 is the opposite of neighbour 2m.
const std::array<Eigen::Vector3i, kNeighbours>& neighbour_offsets();

/// The link of a grid point: 24 triangles over neighbour indices (each a 2-sphere face).
const std::array<std::array<int, 3>, 24>& link_triangles();

/// True when a grid point whose neighbours in X are the set bits of `mask` (bit k:
/// neighbour_offsets()[k]) is simple: adding it to X, or removing it from X ∪ {v}, changes
/// the topology of neither X nor its complement. A table lookup.
bool is_simple(std::uint16_t mask);

}  // namespace hoi::pre::kuhn
