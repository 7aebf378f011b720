# End-to-end tests of the executables as a user runs them: exit codes, exact error texts,
# files written. They start the real binaries from build/bin.
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE fsi_common GTest::gtest_main)
target_compile_definitions(test_cli PRIVATE
  FSI_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FSI_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_cli fsi-structure fsi-coupler fsi-fluid)
gtest_discover_tests(test_cli PROPERTIES LABELS cli)
