find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per file: tests/<component>/test_<name>.cpp -> test_<component>_<name>.
# Each component's tests link only what that component needs, so a component's tests
# build without the rest of the library.
set(PJ_TEST_LIBS_core      pointjet_core)
set(PJ_TEST_LIBS_eval      pointjet_eval pointjet_io pointjet_core)
set(PJ_TEST_LIBS_io        pointjet_io pointjet_eval pointjet_core)
set(PJ_TEST_LIBS_reference pointjet_reference pointjet_eval pointjet_io pointjet_core)
set(PJ_TEST_LIBS_opencl    pointjet)
set(PJ_TEST_LIBS_pipeline  pointjet)
set(PJ_TEST_LIBS_render    pointjet_render pointjet_eval pointjet_io pointjet_core PNG::PNG)
set(PJ_TEST_LIBS_tools     pointjet)

get_filename_component(PJ_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(PJ_TEST_ENV "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")

foreach(component core eval io reference opencl pipeline render tools)
  file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/test_*.cpp)
  foreach(f ${test_files})
    get_filename_component(stem ${f} NAME_WE)
    string(REGEX REPLACE "^test_" "" stem ${stem})
    set(t test_${component}_${stem})
    add_executable(${t} ${f})
    target_link_libraries(${t} PRIVATE ${PJ_TEST_LIBS_${component}} GTest::gtest_main)
    target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(${t} PRIVATE ${PJ_WARNINGS})
    target_compile_definitions(${t} PRIVATE
      PJ_SHARED_DATA_DIR="${PJ_SHARED_DATA}"
      PJ_CLI_PATH="$<$<TARGET_EXISTS:pointjet_cli>:$<TARGET_FILE:pointjet_cli>>")
    if(component STREQUAL "tools" AND TARGET pointjet_cli)
      add_dependencies(${t} pointjet_cli)
    endif()
    # The component is the label: `ctest -L reference` runs one component's tests.
    gtest_discover_tests(${t} DISCOVERY_TIMEOUT 120
      PROPERTIES ENVIRONMENT "${PJ_TEST_ENV}" LABELS ${component})
  endforeach()
endforeach()

# The installed package, used by a separate project through find_package(pointjet).
add_test(NAME Package.FindPackageBuildsAndRunsTheExample
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_BINARY_DIR}/package-test -P ${CMAKE_CURRENT_SOURCE_DIR}/package/test_package.cmake)
set_tests_properties(Package.FindPackageBuildsAndRunsTheExample PROPERTIES
  ENVIRONMENT "${PJ_TEST_ENV}" TIMEOUT 600 LABELS package)
