# kpam2_objects: object categories (paper Sec. II-A, Fig. 3) — instance and fixture generators,
# their box-only collision models, render meshes (OBJ through kpam2_render) and keypoint files.
add_library(kpam2_objects STATIC
  section.cc
  solid.cc
  object_instance.cc
  peg_hole.cc
  hole.cc
  lego.cc
  peg_params_json.cc
  user_mesh.cc
  eraser.cc
)
target_include_directories(kpam2_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(kpam2_objects
  PUBLIC kpam2_core nlohmann_json::nlohmann_json
  PRIVATE kpam2_render assimp::assimp
)
