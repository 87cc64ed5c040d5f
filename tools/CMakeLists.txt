# The `pointjet` command line: one file per command, a thin user of the library.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
file(GLOB tool_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(tool_srcs)
  add_executable(pointjet_cli ${tool_srcs})
  set_target_properties(pointjet_cli PROPERTIES OUTPUT_NAME pointjet)
  target_include_directories(pointjet_cli PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(pointjet_cli PRIVATE pointjet)
  target_compile_options(pointjet_cli PRIVATE ${PJ_WARNINGS})
  install(TARGETS pointjet_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # Programs built at install time (docs/benchmarks.md §7): the installed pointjet builds
  # every OpenCL program, runs each kernel once and writes the binaries where the library
  # looks after the user's own cache, so that a new account's first run compiles nothing.
  # Without an OpenCL device (a package build) it warns and the install goes on; an
  # install to another prefix than the configured one skips it (the library would not
  # look there).
  option(POINTJET_INSTALL_KERNELS "cmake --install runs `pointjet kernels --build`" ON)
  if(POINTJET_INSTALL_KERNELS)
    install(CODE "
      if(NOT \"\${CMAKE_INSTALL_PREFIX}\" STREQUAL \"${CMAKE_INSTALL_PREFIX}\")
        message(STATUS \"Not building the OpenCL programs: the library looks for them in \"
                       \"${CMAKE_INSTALL_FULL_DATADIR}/pointjet/kernels (configured prefix)\")
      else()
        set(pj_dir \"\$ENV{DESTDIR}${CMAKE_INSTALL_FULL_DATADIR}/pointjet/kernels\")
        message(STATUS \"Building the OpenCL programs into \${pj_dir}\")
        execute_process(
          COMMAND \"\$ENV{DESTDIR}${CMAKE_INSTALL_FULL_BINDIR}/pointjet\"
                  kernels --build --clear -q --dir \"\${pj_dir}\"
          RESULT_VARIABLE pj_result)
        if(NOT pj_result EQUAL 0)
          message(WARNING \"pointjet kernels --build failed (\${pj_result}): the first run \"
                          \"of each account compiles the kernels instead\")
        endif()
      endif()
    ")
  endif()
endif()
