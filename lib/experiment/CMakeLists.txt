# kpam2_experiment_io: scenario parsing and validation, trial-record serialisation, result tables.
# The trial runner (which runs the simulation) is a separate target on top of this one.
add_library(kpam2_experiment_io STATIC
  json_fields.cc
  scenario.cc
  scenario_resolved.cc
  scenario_tasks.cc
  trial_record.cc
  read_trials.cc
  tables.cc
)
target_include_directories(kpam2_experiment_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(kpam2_experiment_io
  PUBLIC kpam2_core kpam2_objects kpam2_sim nlohmann_json::nlohmann_json
)
