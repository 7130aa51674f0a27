# CHOLMOD's supernodal numeric factorization without OpenMP, for mercator's calls only.
#
# Debian's libcholmod runs `#pragma omp parallel` regions with num_threads(4) in every supernode
# (copies and scatters): on two cores those threads cost more than they give, and even a serial
# region through libgomp costs a team set-up and a futex wake (ALGORITHMS.md, "Solvers"). The
# process's OpenMP runtime must stay the user's, so instead of overriding it we take a private
# copy of the two objects involved from libcholmod.a (cholmod_factorize.o, cholmod_super_numeric.o)
# with objcopy, rename their exported entry points to mercator_serial_cholmod_*, and point their
# OpenMP calls (GOMP_parallel, omp_get_num_threads, omp_get_thread_num) at the serial stand-ins
# of src/numerics/cholmod_serial.cpp. Everything else they call (CHOLMOD's core, BLAS, LAPACK)
# resolves to the shared libraries as before. The objects become part of libmercator_numerics.a.
#
# Without libcholmod.a (or objcopy), cmake/cholmod_serial_fallback.cpp forwards to the shared
# library's cholmod_factorize_p (same results, CHOLMOD's own OpenMP regions).
#
# mercator_serial_cholmod(TARGET) adds the objects (or the fallback) to TARGET.
function(mercator_serial_cholmod target)
  get_filename_component(_ss_dir "${SuiteSparse_cholmod_LIBRARY}" DIRECTORY)
  find_file(MERCATOR_CHOLMOD_ARCHIVE libcholmod.a HINTS "${_ss_dir}" NO_CACHE)
  find_program(MERCATOR_OBJCOPY NAMES objcopy ${CMAKE_OBJCOPY})
  if(NOT MERCATOR_CHOLMOD_ARCHIVE OR NOT MERCATOR_OBJCOPY OR NOT CMAKE_AR)
    message(STATUS "mercator: libcholmod.a or objcopy not found: CHOLMOD keeps its OpenMP regions")
    target_sources(${target} PRIVATE ${PROJECT_SOURCE_DIR}/cmake/cholmod_serial_fallback.cpp)
    return()
  endif()
  set(dir ${CMAKE_BINARY_DIR}/cholmod_serial)
  set(factorize ${dir}/mercator_cholmod_factorize.o)
  set(super ${dir}/mercator_cholmod_super_numeric.o)
  set(rename_super --redefine-sym cholmod_super_numeric=mercator_serial_cholmod_super_numeric)
  add_custom_command(
    OUTPUT ${factorize} ${super}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}/x
    COMMAND ${CMAKE_COMMAND} -E chdir ${dir}/x ${CMAKE_AR} x ${MERCATOR_CHOLMOD_ARCHIVE}
            cholmod_factorize.o cholmod_super_numeric.o
    COMMAND ${MERCATOR_OBJCOPY}
            --redefine-sym cholmod_factorize_p=mercator_serial_cholmod_factorize_p
            --redefine-sym cholmod_factorize=mercator_serial_cholmod_factorize
            ${rename_super} ${dir}/x/cholmod_factorize.o ${factorize}
    COMMAND ${MERCATOR_OBJCOPY} ${rename_super}
            --redefine-sym GOMP_parallel=mercator_serial_omp_parallel
            --redefine-sym omp_get_num_threads=mercator_serial_omp_get_num_threads
            --redefine-sym omp_get_thread_num=mercator_serial_omp_get_thread_num
            ${dir}/x/cholmod_super_numeric.o ${super}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir}/x
    DEPENDS ${MERCATOR_CHOLMOD_ARCHIVE}
    COMMENT "Private serial copy of CHOLMOD's supernodal factorization"
    VERBATIM)
  set_source_files_properties(${factorize} ${super} PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)
  target_sources(${target} PRIVATE ${factorize} ${super})
endfunction()
