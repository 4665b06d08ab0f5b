find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per area (tests/cpp/<area>/*.cpp), discovered by ctest.
file(GLOB TYREFRIC_TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${TYREFRIC_TEST_AREAS})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area} AND NOT area STREQUAL "support" AND NOT area STREQUAL "fuzz")
    file(GLOB area_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
    if(area_sources)
      add_executable(test_${area} ${area_sources})
      target_link_libraries(test_${area} PRIVATE tyrefric::core tyrefric_warnings GTest::gtest_main)
      # support/ for shared test helpers; cpp/src for private headers under test.
      target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/cpp/src)
      target_link_libraries(test_${area} PRIVATE tomlplusplus::tomlplusplus)
      # Tests that read the bundled data or the test data (tests/data) find them through these.
      target_compile_definitions(test_${area} PRIVATE
        TYREFRIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        TYREFRIC_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60)
    endif()
  endif()
endforeach()

# The areas whose tests check that the real-time path allocates nothing share one counting
# operator new (support/allocation_counter.cpp).
foreach(area can estimator pipeline tyre)
  if(TARGET test_${area})
    target_sources(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/allocation_counter.cpp)
  endif()
endforeach()

# The pipeline tests also run the tyrefric-ecu program on hand-made logs.
if(TARGET test_pipeline AND TARGET tyrefric-ecu)
  add_dependencies(test_pipeline tyrefric-ecu)
  target_compile_definitions(test_pipeline PRIVATE TYREFRIC_ECU_EXECUTABLE="$<TARGET_FILE:tyrefric-ecu>")
endif()
