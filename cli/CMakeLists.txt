add_executable(kpam2 main.cc demo.cc run.cc compare.cc gallery.cc report.cc)
target_link_libraries(kpam2 PRIVATE kpam2_core kpam2_sim kpam2_render kpam2_viz kpam2_experiment CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgproc)
set_target_properties(kpam2 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(kpam2 PRIVATE ${CMAKE_SOURCE_DIR})
