# Fails configuration when the BLAS that libtorch loads is not OpenBLAS: Debian's libtorch links
# the libblas.so.3 alternative, and the reference BLAS there makes every matmul ~15x slower.
function(egom2p_check_blas)
  find_library(EGOM2P_TORCH_CPU_LIB torch_cpu REQUIRED)
  execute_process(COMMAND ldd ${EGOM2P_TORCH_CPU_LIB} OUTPUT_VARIABLE ldd_out
                  RESULT_VARIABLE ldd_rc ERROR_QUIET)
  if(NOT ldd_rc EQUAL 0)
    message(FATAL_ERROR "egom2p: cannot run ldd on ${EGOM2P_TORCH_CPU_LIB} to check its BLAS")
  endif()
  string(REGEX MATCH "libblas\\.so\\.3 => ([^ ]+)" m "${ldd_out}")
  if(NOT m)
    message(FATAL_ERROR "egom2p: ${EGOM2P_TORCH_CPU_LIB} resolves no libblas.so.3:\n${ldd_out}")
  endif()
  get_filename_component(blas_real "${CMAKE_MATCH_1}" REALPATH)
  if(NOT blas_real MATCHES "openblas")
    message(FATAL_ERROR
      "egom2p: libtorch will load the BLAS ${blas_real}, not OpenBLAS (15x slower matmuls).\n"
      "Install libopenblas0-pthread (scripts/setup.sh does) or select it with\n"
      "  update-alternatives --config libblas.so.3-x86_64-linux-gnu")
  endif()
  message(STATUS "egom2p: libtorch BLAS is ${blas_real}")
endfunction()
