# libFuzzer targets, one per reader: fuzz/fuzz_<name>.cpp -> fuzz_<name>. Clang only.
# The io sources are compiled again here with the sanitizers, so that the code under test
# is instrumented; scripts/run-fuzzers.sh builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "POINTJET_BUILD_FUZZERS needs clang: configure with CXX=clang++")
endif()

set(PJ_FUZZ_SANITIZERS address,undefined)
file(GLOB pj_fuzz_io_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
add_library(pointjet_io_fuzz STATIC ${pj_fuzz_io_srcs})
target_include_directories(pointjet_io_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(pointjet_io_fuzz PUBLIC Eigen3::Eigen)
target_compile_options(pointjet_io_fuzz PUBLIC -g -fno-omit-frame-pointer
  -fsanitize=fuzzer-no-link,${PJ_FUZZ_SANITIZERS} -fno-sanitize-recover=undefined)
target_link_options(pointjet_io_fuzz PUBLIC -fsanitize=${PJ_FUZZ_SANITIZERS})

file(GLOB pj_fuzz_targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(f ${pj_fuzz_targets})
  get_filename_component(name ${f} NAME_WE)
  add_executable(${name} ${f})
  target_link_libraries(${name} PRIVATE pointjet_io_fuzz)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${PJ_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# With the test suite on, ctest runs each fuzzer for 10 s from its seeds (new inputs go to
# the build folder, never into fuzz/corpus).
if(POINTJET_BUILD_TESTS)
  foreach(f ${pj_fuzz_targets})
    get_filename_component(name ${f} NAME_WE)
    string(REGEX REPLACE "^fuzz_" "" reader ${name})
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus/${reader})
    add_test(NAME ${name}_10s COMMAND ${name} -max_total_time=10 -timeout=10 -rss_limit_mb=2048
             -max_len=8192 ${CMAKE_CURRENT_BINARY_DIR}/corpus/${reader} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${reader})
  endforeach()
endif()
