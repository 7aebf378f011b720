# Structure tests: analytic beam results, convergence rates, time-integration properties,
# frames, errors. Each links fsi_structure (never the executable).
foreach(t frame_element frame_model modal_analysis static_analysis dynamics registry hydrostatic_load corotational)
  add_executable(test_structure_${t} test_${t}.cpp)
  target_link_libraries(test_structure_${t} PRIVATE fsi_structure GTest::gtest_main)
  gtest_discover_tests(test_structure_${t} TEST_PREFIX "structure." DISCOVERY_TIMEOUT 60)
endforeach()
