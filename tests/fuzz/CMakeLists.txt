# libFuzzer targets (configured only with -DIAHRL_FUZZ=ON and clang; see README.md). Each is also
# a ctest that replays its committed corpus and then runs a bounded number of new inputs.
set(IAHRL_FUZZ_RUNS 20000 CACHE STRING "New inputs per target in the ctest run")
# readable stacks in the reports
find_program(IAHRL_LLVM_SYMBOLIZER NAMES llvm-symbolizer-16 llvm-symbolizer
             PATHS /usr/lib/llvm-16/bin)
set(fuzz_env ASAN_OPTIONS=detect_leaks=1)
if(IAHRL_LLVM_SYMBOLIZER)
  list(APPEND fuzz_env ASAN_SYMBOLIZER_PATH=${IAHRL_LLVM_SYMBOLIZER})
endif()
# The decision core's checkpoint loader, instrumented (its sources, not the normal build's library).
find_package(Eigen3 REQUIRED)
find_package(ZLIB REQUIRED)
set(decision_src ${PROJECT_SOURCE_DIR}/components/decision/src)
add_library(iahrl_fuzz_decision STATIC ${decision_src}/nets.cpp ${decision_src}/sac.cpp
                                       ${decision_src}/observation.cpp)
target_include_directories(iahrl_fuzz_decision PUBLIC ${decision_src})
target_link_libraries(iahrl_fuzz_decision PUBLIC Eigen3::Eigen ZLIB::ZLIB iahrl_files)
target_compile_options(iahrl_fuzz_decision PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                                   -fno-sanitize-recover=undefined -g)

# The driving messages' checks, instrumented (driving_core's source, not the normal build's library).
set(driving_src ${PROJECT_SOURCE_DIR}/components/driving_core)
add_library(iahrl_fuzz_checks STATIC ${driving_src}/src/checks.cpp)
target_include_directories(iahrl_fuzz_checks PUBLIC ${driving_src}/include)
target_link_libraries(iahrl_fuzz_checks PUBLIC iahrl::interfaces)
target_compile_options(iahrl_fuzz_checks PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                                 -fno-sanitize-recover=undefined -g)

foreach(target mcap cdr bringup checkpoint checks)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  if(target STREQUAL "checkpoint")
    target_link_libraries(fuzz_${target} PRIVATE iahrl_fuzz_decision)
  elseif(target STREQUAL "checks")
    target_link_libraries(fuzz_${target} PRIVATE iahrl_fuzz_checks)
  else()
    target_link_libraries(fuzz_${target} PRIVATE iahrl::graph)
  endif()
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined
                                                -fno-sanitize-recover=undefined -g)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  add_test(NAME fuzz_${target}
           # new inputs go to the first directory (the build's), the seeds are only read
           COMMAND ${CMAKE_COMMAND} -E env ${fuzz_env} $<TARGET_FILE:fuzz_${target}>
                   -runs=${IAHRL_FUZZ_RUNS} -max_len=65536 -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash_${target}_
                   ${CMAKE_CURRENT_BINARY_DIR}/work_${target} ${corpus}/seeds)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/work_${target})
  # every input that once crashed stays a regression test
  file(GLOB regressions ${corpus}/regressions/*)
  foreach(r IN LISTS regressions)
    get_filename_component(rname ${r} NAME)
    add_test(NAME fuzz_${target}_regression_${rname}
             COMMAND ${CMAKE_COMMAND} -E env ${fuzz_env} $<TARGET_FILE:fuzz_${target}> ${r})
  endforeach()
endforeach()
