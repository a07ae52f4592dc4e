hoi_add_test(core_retarget_test SOURCES retargeter_test.cpp hand_glass_test.cpp balance_test.cpp raw_surface_test.cpp bike_test.cpp
  LIBS hoi::retarget hoi::assets hoi::preprocess)
target_include_directories(core_retarget_test PRIVATE ${PROJECT_SOURCE_DIR})
# Counts heap allocations around the per-frame call (replaces global operator new).
hoi_add_test(core_retarget_alloc_test SOURCES retargeter_alloc_test.cpp
  LIBS hoi::retarget hoi::assets hoi::preprocess)
target_include_directories(core_retarget_alloc_test PRIVATE ${PROJECT_SOURCE_DIR})
hoi_add_test(core_retarget_preset_test SOURCES preset_test.cpp posture_test.cpp lm_solver_test.cpp contacts_test.cpp follower_test.cpp LIBS hoi::retarget)
