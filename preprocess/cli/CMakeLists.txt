# hoi-preprocess: one file per subcommand (command.h), main.cpp dispatches.
add_executable(hoi-preprocess main.cpp command.cpp build_map_command.cpp query_command.cpp inspect_command.cpp
  template_command.cpp import_command.cpp clean_command.cpp correspond_command.cpp pair_command.cpp
  distance_command.cpp)
target_link_libraries(hoi-preprocess PRIVATE hoi_preprocess hoi::assets hoi::map CLI11::CLI11
  hoi_warnings)
# Where scripts, benches and docs find it: build/<preset>/preprocess/hoi-preprocess.
set_target_properties(hoi-preprocess PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/preprocess)
install(TARGETS hoi-preprocess)
