# Embeds every kernels/*.cl into the library as a C++ string, so that an installed
# library never looks for files. The generated source defines
#   const pointjet::detail::KernelSource* pointjet::detail::kernel_sources(std::size_t* count)
# (see src/opencl/kernel_sources.hpp). Rebuilt whenever a .cl file changes.
set(_PJ_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/EmbedKernelsScript.cmake)
function(pointjet_embed_kernels out_var kernel_dir)
  file(GLOB cl_files CONFIGURE_DEPENDS ${kernel_dir}/*.cl)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/generated/pointjet_kernels.cpp)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DKERNEL_DIR=${kernel_dir} -P ${_PJ_EMBED_SCRIPT}
    DEPENDS ${cl_files} ${_PJ_EMBED_SCRIPT}
    COMMENT "Embedding OpenCL kernels")
  set(${out_var} ${out} PARENT_SCOPE)
endfunction()
