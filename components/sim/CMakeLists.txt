# The SUMO environment: the task networks, libiahrl_sim (the environment without DDS), one
# backend module per SUMO API (libsumo in-process, libtraci over a socket), and the
# sim::SumoBridge component.
find_program(IAHRL_NETCONVERT netconvert REQUIRED)
set(IAHRL_SUMO_HOME /usr/share/sumo CACHE PATH "SUMO_HOME of Debian's sumo package")
set(IAHRL_TASKS three_way four_way five_way roundabout lane_change CACHE INTERNAL "")
set(nets)
foreach(task IN LISTS IAHRL_TASKS)
  set(dir ${CMAKE_CURRENT_SOURCE_DIR}/networks/${task})
  set(net ${CMAKE_BINARY_DIR}/sumo/${task}.net.xml)
  add_custom_command(
    OUTPUT ${net}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/sumo
    COMMAND ${CMAKE_COMMAND} -E env SUMO_HOME=${IAHRL_SUMO_HOME}
            ${IAHRL_RUN_QUIET} ${IAHRL_NETCONVERT}
            --node-files ${dir}/${task}.nod.xml --edge-files ${dir}/${task}.edg.xml
            --no-turnarounds true --offset.disable-normalization true
            --xml-validation never --output-file ${net}
    DEPENDS ${dir}/${task}.nod.xml ${dir}/${task}.edg.xml
    COMMENT "netconvert: ${task}"
    VERBATIM)
  list(APPEND nets ${net})
endforeach()
add_custom_target(iahrl_sumo_networks ALL DEPENDS ${nets})

find_library(IAHRL_LIBSUMO sumocpp REQUIRED)
find_library(IAHRL_LIBTRACI tracicpp REQUIRED)

# The environment core (no DDS; geometry, lanes and the vehicle model come from
# components/driving_core), shared so its backend modules and networks are found beside it.
add_library(iahrl_sim SHARED src/sim_core.cpp src/tasks.cpp src/sumo_env.cpp src/sumo_api_loader.cpp)
target_include_directories(iahrl_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(iahrl_sim PUBLIC iahrl_driving_core PRIVATE iahrl_warnings ${CMAKE_DL_LIBS})
set_target_properties(iahrl_sim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IAHRL_LIB_DIR})
add_dependencies(iahrl_sim iahrl_sumo_networks)

foreach(backend libsumo libtraci)
  add_library(iahrl_sumo_${backend} MODULE src/sumo_api_${backend}.cpp)
  target_include_directories(iahrl_sumo_${backend} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  set_target_properties(iahrl_sumo_${backend} PROPERTIES
    PREFIX "lib" CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${IAHRL_LIB_DIR})
  target_link_libraries(iahrl_sumo_${backend} PRIVATE iahrl_warnings)
  add_dependencies(iahrl_sim iahrl_sumo_${backend})
endforeach()
target_link_libraries(iahrl_sumo_libsumo PRIVATE ${IAHRL_LIBSUMO})
target_link_libraries(iahrl_sumo_libtraci PRIVATE ${IAHRL_LIBTRACI})

iahrl_add_component(iahrl_sim_components SOURCES sumo_bridge_component.cpp
                    LIBS iahrl_sim iahrl_driving_msgs)
