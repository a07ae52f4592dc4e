# TetGen (AGPL-3.0) lives in this one target; only hoi-preprocess links it.
add_library(hoi_tetgen_mesher tetgen_mesher.cpp)
target_include_directories(hoi_tetgen_mesher PRIVATE ${TETGEN_INCLUDE_DIR})
target_link_libraries(hoi_tetgen_mesher PUBLIC hoi::geometry PRIVATE ${TETGEN_LIBRARY} hoi_warnings)

# CHOLMOD (SuiteSparse; LGPL-2.1+ for its Cholesky module, GPL-2+ for Supernodal): the sparse
# Cholesky of the harmonic solve. Offline only, like TetGen.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY NAMES cholmod REQUIRED)

find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(hoi_preprocess interaction_space.cpp harmonic_map.cpp untangle.cpp build_map.cpp
  mesh_io.cpp scene_import.cpp decimate.cpp shrink_wrap.cpp revolution_warp.cpp correspond.cpp
  rigid_icp.cpp clean.cpp progress.cpp report.cpp pair_spec.cpp pair_pipeline.cpp
  kuhn_topology.cpp marching_tets.cpp genus0_surface.cpp fidelity.cpp object_regions.cpp distance_field.cpp)
add_library(hoi::preprocess ALIAS hoi_preprocess)
target_link_libraries(hoi_preprocess
  PUBLIC hoi::map hoi::geometry
  PRIVATE hoi::proto hoi_tetgen_mesher OpenMeshCore OpenMeshTools assimp::assimp hoi::yaml ${CHOLMOD_LIBRARY} hoi_warnings)
target_include_directories(hoi_preprocess PRIVATE ${CHOLMOD_INCLUDE_DIR})

add_subdirectory(cli)
