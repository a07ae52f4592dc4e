# hoi_add_fuzz(NAME SOURCE LIBS...): a libFuzzer binary under clang with HOI_FUZZ=ON, else a
# standalone mutation run registered in ctest (bounded: HOI_FUZZ_ITERATIONS inputs).
option(HOI_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(HOI_FUZZ_ITERATIONS 200000 CACHE STRING "Mutated inputs per fuzz target in ctest")
function(hoi_add_fuzz name source extra_source)
  if(HOI_FUZZ)
    add_executable(${name} ${source} ${extra_source})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} ${source} ${extra_source} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_driver.cpp)
    add_test(NAME ${name} COMMAND ${name} ${HOI_FUZZ_ITERATIONS} 1)
    set_tests_properties(${name} PROPERTIES TIMEOUT 300)
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} hoi_warnings)
endfunction()

# extra_source: a second file of the target (or "" for none).
hoi_add_fuzz(fuzz_map_decoder map_decoder_fuzz.cpp "" hoi::map)
hoi_add_fuzz(fuzz_map_payload map_payload_fuzz.cpp map_decoder_fuzz.cpp hoi::map hoi::proto)
target_compile_definitions(fuzz_map_payload PRIVATE HOI_MAP_PAYLOAD_FUZZ)
hoi_add_fuzz(fuzz_stream stream_fuzz.cpp "" hoi::protocol hoi::body)
hoi_add_fuzz(fuzz_room_config room_config_fuzz.cpp "" hoi::server)
