# Agents from outside the harness (examples/agents/README.md).
# The paper's closed-loop insertion agent behind the plug-in ABI: built from the agent's own
# sources (position-independent, for a shared library) and the ABI header only.
add_library(kpam2_insertion_plugin MODULE
  agents/insertion_plugin/insertion_plugin.cc
  ${PROJECT_SOURCE_DIR}/lib/agent/insertion_agent.cc
  ${PROJECT_SOURCE_DIR}/lib/agent/agent.cc
  ${PROJECT_SOURCE_DIR}/lib/sensing/wrench.cc)
target_include_directories(kpam2_insertion_plugin PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(kpam2_insertion_plugin PRIVATE Eigen3::Eigen)
set_target_properties(kpam2_insertion_plugin PROPERTIES POSITION_INDEPENDENT_CODE ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/agents)
