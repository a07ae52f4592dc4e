include(GoogleTest)

# hoi_add_test(NAME SOURCES... LIBS ...): one gtest binary, each TEST registered in ctest.
function(hoi_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main hoi_warnings)
  target_compile_definitions(${name} PRIVATE
    HOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HOI_BINARY_DIR="${PROJECT_BINARY_DIR}"
    HOI_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(preprocess)
add_subdirectory(fuzz)
add_subdirectory(core/body)
add_subdirectory(core/retarget)
add_subdirectory(clients)
add_subdirectory(server)
add_subdirectory(pyclient)
add_subdirectory(eval)
