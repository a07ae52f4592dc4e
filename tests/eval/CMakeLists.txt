# The evaluation (scripts/eval.sh) end to end: a procedural scenario always, the ground-truth
# tool on real clips when ../shared/data exists. Each runs in a few seconds.
add_test(NAME eval_chair_lower
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(eval_chair_lower PROPERTIES TIMEOUT 120 LABELS eval)
add_test(NAME eval_groundtruth_real
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_groundtruth_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(eval_groundtruth_real PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS eval)
# The measures the eval/ package computes itself (seated phase, seat placement, angles).
add_test(NAME eval_python_unit COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/eval_measures_test.py)
set_tests_properties(eval_python_unit PROPERTIES TIMEOUT 60 LABELS eval)
# The quick real-clip scenarios (about 20 s together); the raw-mesh ones (40-80 s each) only in
# scripts/eval.sh --all.
add_test(NAME eval_real_clips
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_real_clips_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(eval_real_clips PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS eval)
# The seat matrix on ChairA <-> ChairD (about 60 s); all 20 ordered pairs in scripts/eval.sh seats.
add_test(NAME eval_seats_subset
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_seats_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(eval_seats_subset PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 LABELS eval)
