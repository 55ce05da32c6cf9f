# SUMO road networks of the paper's five tasks, from the plain node/edge XML in networks/,
# converted with netconvert at build time into ${CMAKE_BINARY_DIR}/sumo/<task>.net.xml.
# (sim::SumoBridge, which runs the tasks, comes with the SUMO environment.)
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
