# Benchmarks print numbers and assert nothing (machines here are shared and noisy).
add_executable(bench_build_map bench_build_map.cpp)
target_link_libraries(bench_build_map PRIVATE hoi::preprocess hoi::assets benchmark::benchmark hoi_warnings)

add_executable(bench_spatial_map bench_spatial_map.cpp)
target_link_libraries(bench_spatial_map PRIVATE hoi::preprocess hoi::assets hoi::map
  benchmark::benchmark hoi_warnings)

add_executable(bench_retarget bench_retarget.cpp)
target_link_libraries(bench_retarget PRIVATE hoi::retarget hoi::preprocess hoi::assets
  benchmark::benchmark hoi_warnings)

# The whole offline stage per pair (a timed run printing per-stage medians; pairs take seconds).
add_executable(bench_pair bench_pair.cpp)
target_link_libraries(bench_pair PRIVATE hoi::preprocess hoi::assets hoi_warnings)
target_compile_definitions(bench_pair PRIVATE HOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
