# The decision layer: the attention network and the MLP on Eigen, discrete SAC, the
# decision::AttentionSac component (IAHRL and H-CtRL) and the RANDOM / H-RANDOM baselines.
find_package(Eigen3 REQUIRED)
add_library(iahrl_decision_core STATIC src/nets.cpp src/sac.cpp src/observation.cpp)
target_include_directories(iahrl_decision_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(iahrl_decision_core PUBLIC Eigen3::Eigen PRIVATE iahrl_files iahrl_warnings)
if(IAHRL_NATIVE)
  # Eigen's products vectorise with the machine's SIMD (measured: 2-3x faster SAC updates).
  # PUBLIC: every translation unit of a binary that includes Eigen must be compiled alike (mixed
  # -march builds of Eigen's inline templates corrupt memory); components are shared libraries with
  # hidden symbols, so this stays inside the decision binaries. GCC 12 reports a false
  # -Wmaybe-uninitialized inside its own AVX-512 intrinsics for Eigen's cwiseMax.
  target_compile_options(iahrl_decision_core PUBLIC -march=native -Wno-maybe-uninitialized)
endif()
iahrl_add_component(iahrl_decision_components SOURCES random_policy_component.cpp attention_sac_component.cpp
                    LIBS iahrl_decision_core iahrl_driving_msgs iahrl_files)
